extends: ../sim_tracking.yaml
#set head.type=trackers.kcf
#set camera.seed=7
#set kalman.q_angle=0.5
