# @package _global_
# A camera's video through the segmenter and Eq. (1): masks, overlay video, reward terms per
# frame (CSV and plot) and a report page, in <run dir>/monitor/.
#   python -m orchestrator +experiment=monitor monitor.input=camera.mp4 \
#     monitor.checkpoint=outputs/wood/RUN/segmenter/best.pt \
#     'monitor.window_corners=[[102,40],[598,52],[590,930],[95,921]]'
# input: a video file, a folder of images or a stream URL; window_corners: the plexiglass
# window's top-left, top-right, bottom-right, bottom-left corners in camera pixels. The scene
# group gives the window's reward window and red region, the reward group Eq. (1)'s constants.
# In the main job (stage monitor, after the segmenter) the run's own segmenter reads the camera
# and the run's report.html shows the camera's Fig. 19 panel beside the shifted set's:
#   python -m orchestrator +experiment=wood monitor.input=camera.mp4 \
#     'monitor.window_corners=[[102,40],[598,52],[590,930],[95,921]]'
experiment_name: monitor
stages: [monitor]
monitor:               # input, checkpoint and window_corners have no default: give them
  belt_speed: 1.0
