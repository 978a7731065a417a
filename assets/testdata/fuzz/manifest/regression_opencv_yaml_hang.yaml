%YAML:1.0
---
start_fen: "8/8/8/8/8/8/8/K6k w - - 0 1"
frames:
 - a.png
- --
