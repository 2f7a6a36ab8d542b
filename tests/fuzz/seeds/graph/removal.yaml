extends: ../offline_tracking.yaml
nodes:
  overlay: null
#set source.path=/nonexistent.avi
