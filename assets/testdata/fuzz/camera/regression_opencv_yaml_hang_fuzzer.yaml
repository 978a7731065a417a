%YAML:1.0
---
# assets/catrix: !vcpo-en!matrix
   rows: 1
   cols: 3
----assets/catrix: !e 3-----]
