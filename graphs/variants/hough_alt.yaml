# Head detection by OpenCV's HOUGH_GRADIENT_ALT instead of the classic gradient Hough.
extends: ../sim_tracking.yaml
graph: sim_tracking_hough_alt
nodes:
  heads: { params: { method: gradient_alt } }
