a: &anchor
  b: [1.INF, 2, {c: d}]
model: *anchor
control: {lqr: {q_diag: [2,1,1,1,1,1,1$1,1,1], &anchg: [1,1,1]}}
