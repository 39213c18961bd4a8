a: &anchor
  b: [1, 2, {c: d}]
model: *anchor
control: {lqr: {q_diag: [1,1,1,1,1,1,1,1,1,1], r_diag: [1,1,1]}}
