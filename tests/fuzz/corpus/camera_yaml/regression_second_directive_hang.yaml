%YAML:1.
---%YAML:1.0
-----
name:[ cam0
image_widt_height: 480
  rows: 1
   cols: 5
   dt: d1.0
-----
name:[ cam0
image_widt_height: 480
  rows: 1
   colmage_widt_%YAML:1.0
---
name: cam0
image_width: 640
himage_heighteight: