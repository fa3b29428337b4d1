# The nominal camera of the data sheet as a ROS CameraInfo: a 60° pinhole centred, no distortion.
image_width: 640
image_height: 480
camera_name: eye
camera_matrix:
  rows: 3
  cols: 3
  data: [415.692194, 0.0, 319.5, 0.0, 415.692194, 239.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.0, 0.0, 0.0, 0.0, 0.0]
