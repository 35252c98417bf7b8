"""The choices a vision configuration is checked against: network names (as configs and
checkpoints spell them) and median-filter apertures.

Apart from :mod:`afrlift.vision.models` and :mod:`afrlift.vision.preprocess` (which import
torch), so a configuration is checked without importing torch; a test holds them in step.
"""
MODEL_NAMES = ("unet", "transunet")
"""Keys of :data:`afrlift.vision.models.MODELS`."""

MEDIAN_KSIZES = (0, 1, 3, 5, 7)
"""Median-filter apertures [px] of the Table 1 preprocessing (0 or 1: none)."""
