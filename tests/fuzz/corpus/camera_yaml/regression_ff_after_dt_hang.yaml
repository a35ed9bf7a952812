%YAML:1.
---%YAML:1.0
-----
name: cam0
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 35
   dt: ÿÿÿÿÿÿÿÿÿÿÿÿÿÿ. ]
