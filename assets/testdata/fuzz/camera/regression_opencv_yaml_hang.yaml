%YAML:1.0
---
   rows: 1
----a: !e 3]
