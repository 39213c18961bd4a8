---
platform: od
...
---
platform: pt
