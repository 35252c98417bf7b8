"""UNET and TransUNET: Table 1 parameter counts, shapes, input sizes."""
from __future__ import annotations

import pytest
import torch

from afrlift.vision import models
from afrlift.vision.models import TransUNet, UNet, build_model, count_parameters


def test_article_unet_has_exactly_31_037_633_trainable_parameters_and_runs_a_batch():
    m = UNet(in_channels=3, width=64)
    assert count_parameters(m) == 31_037_633
    m.eval()
    with torch.no_grad():
        out = m(torch.rand(1, 3, 32, 48))
    assert out.shape == (1, 1, 32, 48)


def test_article_transunet_has_about_149_8_million_parameters_and_runs_a_batch():
    m = TransUNet()
    n = count_parameters(m)
    assert abs(n - 149_820_143) <= 0.05 * 149_820_143, n
    assert len(m.layers) == 8
    m.eval()
    with torch.no_grad():  # small input: the positional embedding is interpolated from 20 x 31
        out = m(torch.rand(1, 3, 32, 48))
    assert out.shape == (1, 1, 32, 48)


def small_transunet(**kw):
    args = dict(widths=(4, 8, 8), embed_dim=16, num_heads=2, mlp_dim=32, decoder_width=16,
                img_size=(320, 496), dropout=0.0)
    args.update(kw)
    return TransUNet(**args)


def test_transunet_takes_the_article_resolution_and_other_sizes_divisible_by_its_stride():
    m = small_transunet().eval()
    assert m.stride == 16
    with torch.no_grad():
        assert m(torch.rand(1, 3, 320, 496)).shape == (1, 1, 320, 496)   # H=320, W=496
        assert m(torch.rand(2, 3, 96, 160)).shape == (2, 1, 96, 160)     # interpolated positions
    m1 = small_transunet(patch_size=1, img_size=(96, 160)).eval()
    with torch.no_grad():
        assert m1(torch.rand(1, 3, 40, 64)).shape == (1, 1, 40, 64)
    with pytest.raises(ValueError, match="multiples of 16"):
        m(torch.rand(1, 3, 40, 40))


def test_unet_widths_and_depths_are_configurable():
    m = UNet(width=4, depth=3)
    assert m.stride == 8
    assert m(torch.rand(2, 3, 24, 40)).shape == (2, 1, 24, 40)
    assert count_parameters(UNet(width=4)) < count_parameters(UNet(width=8)) < 31_037_633
    with pytest.raises(ValueError, match="multiples of 8"):
        m(torch.rand(1, 3, 20, 40))


def test_bad_model_arguments_name_parameter_and_range():
    with pytest.raises(ValueError, match=r"width must be an integer in \[1, 1024\], got 0"):
        UNet(width=0)
    with pytest.raises(ValueError, match=r"embed_dim \(10\) must be divisible by num_heads \(3\)"):
        small_transunet(embed_dim=10, num_heads=3)
    with pytest.raises(ValueError, match=r"model name must be one of \('unet', 'transunet'\), got 'vit'"):
        build_model("vit")
    assert models.MODELS["unet"] is UNet


def test_unet_channels_per_level_and_batchnorm_folding_give_the_same_output():
    from afrlift.vision.models.fuse import fold_batchnorm
    torch.manual_seed(0)
    m = UNet(widths=[4, 8, 16])
    assert m.config["depth"] == 3 and m.config["widths"] == [4, 8, 16] and m.stride == 8
    assert m.ups[0].in_channels == 32 and m.ups[1].in_channels == 16 and m.head.in_channels == 4
    assert count_parameters(UNet(widths=[8, 16, 32, 64])) == count_parameters(UNet(width=8))
    m.train()
    m(torch.rand(4, 3, 16, 24))          # move the BN running statistics off their defaults
    m.eval()
    x = torch.rand(2, 3, 16, 24)
    f = fold_batchnorm(m)
    assert not any(isinstance(k, torch.nn.BatchNorm2d) for k in f.modules())
    assert any(isinstance(k, torch.nn.BatchNorm2d) for k in m.modules())   # the original is untouched
    with torch.no_grad():
        assert torch.allclose(f(x), m(x), atol=1e-5)
    with pytest.raises(ValueError, match=r"widths\[1\] must be an integer in \[1, 1024\], got 0"):
        UNet(widths=[4, 0])


def test_unet_patch_stem_halves_the_blocks_resolution_and_keeps_every_output_pixel():
    from afrlift.vision.models.fuse import fold_batchnorm
    torch.manual_seed(0)
    m = UNet(widths=[8, 8, 16], patch_size=2)
    assert m.stride == 2 * 2 ** 3 and m.config["patch_size"] == 2
    assert "patch_size" not in UNet(widths=[8, 8, 16]).config        # old checkpoints rebuild alike
    # by hand: the plain net on 8 input channels, its 1x1 head (8 weights + 1 bias) replaced by the
    # stem (2x2 conv 3->8 without bias, BN scale and shift) and a 2x2 transposed conv 8->1 with bias
    plain = count_parameters(UNet(in_channels=8, widths=[8, 8, 16]))
    assert count_parameters(m) == plain - (8 + 1) + (3 * 8 * 4 + 2 * 8) + (8 * 4 + 1)
    m.train()
    m(torch.rand(4, 3, 32, 48))
    m.eval()
    x = torch.rand(2, 3, 32, 48)
    with torch.no_grad():
        out = m(x)
        assert out.shape == (2, 1, 32, 48)
        assert torch.allclose(fold_batchnorm(m)(x), out, atol=1e-5)
        # the blocks run on 16 x 24: the first level's feature maps are half the frame's size
        assert m.downs[0](m.stem(x)).shape[-2:] == (16, 24)
    assert count_parameters(UNet(**m.config)) == count_parameters(m)
    with pytest.raises(ValueError, match="multiples of 16"):
        m(torch.rand(1, 3, 24, 48))
    with pytest.raises(ValueError, match=r"patch_size must be an integer in \[1, 8\], got 0"):
        UNet(patch_size=0)


def test_light_channels_divide_the_frame_by_its_local_light():
    from afrlift.vision.models.light_channels import FLOOR, LightChannels, divided_by_light
    # a uniform grey frame of value a: its local light is a, so each copy is 0.5 a / (a + FLOOR)
    a = 0.3
    x = torch.full((1, 3, 40, 64), a)
    for kind in ("brightness", "colour"):
        torch.testing.assert_close(divided_by_light(x, kind), torch.full_like(x, 0.5 * a / (a + FLOOR)))
    # a dim half and a bright half (x 4): far from the edge between them (more than the blur's
    # 40 px) the copies differ by the floor's share alone, where the frame differs four-fold
    x = torch.full((1, 3, 48, 240), 0.1)
    x[..., 120:] = 0.4
    y = divided_by_light(x, "brightness")
    dim, bright = y[0, :, :, :40].mean().item(), y[0, :, :, -40:].mean().item()
    assert dim == pytest.approx(0.5 * 0.1 / 0.12, rel=1e-5) and bright == pytest.approx(0.5 * 0.4 / 0.42, rel=1e-5)
    # a colour cast (red x 2): "colour" removes it, "brightness" keeps the hue
    rgb = torch.tensor([0.2, 0.3, 0.4]).view(1, 3, 1, 1).expand(1, 3, 40, 64).clone()
    cast = rgb * torch.tensor([2.0, 1.0, 1.0]).view(1, 3, 1, 1)
    c = divided_by_light(cast, "colour")   # each channel over itself: 0.5 v / (v + FLOOR)
    for k, v in enumerate((0.4, 0.3, 0.4)):
        torch.testing.assert_close(c[0, k], torch.full((40, 64), 0.5 * v / (v + FLOOR)))
    b = divided_by_light(cast, "brightness")   # all over one luminance: the channels' ratios kept
    torch.testing.assert_close(b[0, 0] / b[0, 1], torch.full((40, 64), 0.4 / 0.3))
    assert LightChannels(["brightness", "colour"])(rgb).shape == (1, 9, 40, 64)
    assert LightChannels([])(rgb) is rgb


def test_contrast_channels_are_the_local_contrast_of_the_logarithm_and_ignore_gain_and_gamma():
    from afrlift.vision.models.light_channels import CONTRAST_SPREAD_FLOOR, FLOOR, LightChannels, log_contrast
    # a one-pixel checkerboard of a and b: every local mean of the logarithm is the midpoint, its
    # spread the half difference d, so each pixel is +-d / (d + floor) / 3 (hand computed)
    def board(a, b):
        yy, xx = torch.meshgrid(torch.arange(48), torch.arange(80), indexing="ij")
        return torch.where(((yy + xx) % 2 == 0), a, b).float().expand(1, 3, 48, 80).clone()
    a, b = 0.6, 0.3
    d = 0.5 * (torch.log(torch.tensor(a + FLOOR)) - torch.log(torch.tensor(b + FLOOR)))
    want = d / (d + CONTRAST_SPREAD_FLOOR) / 3.0
    y = log_contrast(board(a, b))
    torch.testing.assert_close(y[0, :, 0, 0], want.expand(3))
    torch.testing.assert_close(y[0, :, 0, 1], -want.expand(3))
    # a camera's gain x 0.7 and gamma 1 / 0.75 (the logarithm's shift and scale): the same up to
    # what the floor adds to the darkened values
    for gain, gamma in ((0.7, 1.0), (1.0, 0.75), (0.7, 0.75)):
        a2, b2 = gain * a ** (1 / gamma), gain * b ** (1 / gamma)
        d2 = 0.5 * (torch.log(torch.tensor(a2 + FLOOR)) - torch.log(torch.tensor(b2 + FLOOR)))
        y2 = log_contrast(board(a2, b2))
        torch.testing.assert_close(y2[0, 0, 0, 0], d2 / (d2 + CONTRAST_SPREAD_FLOOR) / 3.0)
        assert abs(float(y2[0, 0, 0, 0] - want)) < 0.04
    assert LightChannels(["brightness", "contrast"])(board(a, b)).shape == (1, 9, 48, 80)


def test_unet_with_light_channels_rebuilds_from_its_config_and_folds():
    from afrlift.vision.models.fuse import fold_batchnorm
    torch.manual_seed(0)
    m = UNet(widths=[8, 8, 16], patch_size=2, light_channels=["brightness"])
    assert m.config["light_channels"] == ["brightness"]
    assert "light_channels" not in UNet(widths=[8, 8, 16]).config     # old checkpoints rebuild alike
    # the stem sees 6 channels: 3 x 8 x 4 more weights than on the frame alone
    assert count_parameters(m) == count_parameters(UNet(widths=[8, 8, 16], patch_size=2)) + 3 * 8 * 4
    m.train()
    m(torch.rand(4, 3, 32, 48))
    m.eval()
    x = torch.rand(2, 3, 32, 48)
    with torch.no_grad():
        assert torch.allclose(fold_batchnorm(m)(x), m(x), atol=1e-5)
        copy = UNet(**m.config).eval()
        copy.load_state_dict(m.state_dict())
        assert torch.equal(copy(x), m(x))
    with pytest.raises(ValueError, match=r"light_channels must be one of \('brightness', 'colour', 'contrast'\), got 'gain'"):
        UNet(light_channels=["gain"])
    with pytest.raises(ValueError, match=r"'in_channels' = 4 is not allowed; allowed: 3 \(RGB\) with light_channels"):
        UNet(in_channels=4, light_channels=["brightness"])
