"""Monitor: a real camera's video through the segmenter and the reward (the article's Fig. 19
use of the network, and Eq. (1) per frame).

Reads any OpenCV source (a video file, a folder of images, a stream URL), maps the plexiglass
window to the segmenter's image through the homography of its four corners in the camera image,
segments every frame, and writes the masks, an overlay video, a CSV and a plot of the reward's
terms per frame, and a report page. It sits after ``vision`` and ``reward`` in the stage order::

    from afrlift.monitor import MonitorConfig, run_monitor
    result = run_monitor(MonitorConfig(input="camera.mp4", checkpoint="best.pt",
                                       window_corners=((102, 40), (598, 52), (590, 930), (95, 921)),
                                       geometry=window_geometry(scene)), "out/")
"""
from afrlift.monitor.config import MonitorConfig
from afrlift.monitor.frame_terms import FrameAgreement, frame_agreement, frame_terms
from afrlift.monitor.homography import WindowHomography
from afrlift.monitor.run import MonitorResult, run_monitor
from afrlift.monitor.source import frame_source

__all__ = ["MonitorConfig", "MonitorResult", "run_monitor", "WindowHomography", "frame_source",
           "frame_terms", "frame_agreement", "FrameAgreement"]
