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

The names below are imported on first use (PEP 562): the config schema reads
:class:`MonitorConfig` without paying for OpenCV and torch.
"""
from __future__ import annotations

from afrlift._lazy import lazy_package

lazy_package(__name__, {
    "MonitorConfig": "afrlift.monitor.config",
    "FrameAgreement": "afrlift.monitor.frame_terms", "frame_agreement": "afrlift.monitor.frame_terms",
    "frame_terms": "afrlift.monitor.frame_terms",
    "WindowHomography": "afrlift.monitor.homography",
    "MonitorResult": "afrlift.monitor.run", "run_monitor": "afrlift.monitor.run",
    "frame_source": "afrlift.monitor.source",
})

__all__ = ["MonitorConfig", "MonitorResult", "run_monitor", "WindowHomography", "frame_source",
           "frame_terms", "frame_agreement", "FrameAgreement"]
