"""The choices a vision configuration is checked against: network names (as configs and
checkpoints spell them) and median-filter apertures.

Apart from :mod:`afrlift.vision.models` and :mod:`afrlift.vision.preprocess` (which import
torch), so a configuration is checked without importing torch; a test holds them in step.
"""
MODEL_NAMES = ("unet", "transunet")
"""Keys of :data:`afrlift.vision.models.MODELS`."""

LIGHT_KINDS = ("brightness", "colour", "contrast")
"""Kinds of the UNET's light channels (models/light_channels.py)."""

MEDIAN_KSIZES = (0, 1, 3, 5, 7)
"""Median-filter apertures [px] of the Table 1 preprocessing (0 or 1: none)."""


def unet_stride(width: int = 64, depth: int = 4, widths=None, patch_size: int = 1, **_) -> int:
    """The stride of a UNet built with these keyword arguments (the others are ignored):
    patch_size * 2**depth, the depth being ``len(widths)`` where widths are given. Image and
    crop sizes must be multiples of it."""
    return patch_size * 2 ** (len(widths) if widths is not None else depth)
