"""Data-parallel shares: replicas share the parameters, the averaged share gradients are the
full batch's gradient where the loss is a mean over images, and training is reproducible."""
from __future__ import annotations

import pytest
import torch
from torch import nn

from afrlift.pipeline.segmenter import keyed_train_config
from afrlift.vision.checkpoint import load_checkpoint
from afrlift.vision.data_parallel import DataParallel, has_dropout, replica
from afrlift.vision.train import random_crops, train
from afrlift.vision.train_config import TrainConfig

from tests.vision.test_train import Discs, cfg   # noqa: F401  (the same small training set)


def test_a_replica_shares_the_parameter_tensors_and_owns_its_buffers():
    m = nn.Sequential(nn.Conv2d(3, 4, 3, padding=1), nn.BatchNorm2d(4))
    r = replica(m)
    assert all(a is b for a, b in zip(m.parameters(), r.parameters()))
    assert all(a is not b for a, b in zip(m.buffers(), r.buffers()))
    with torch.no_grad():
        m[0].weight.add_(1.0)                  # an optimizer step on the master is the replica's
    assert torch.equal(m[0].weight, r[0].weight)
    r.train()(torch.rand(2, 3, 8, 8))          # the replica's batch statistics stay its own
    assert not torch.equal(m[1].running_mean, r[1].running_mean)


def test_share_gradients_average_to_the_full_batch_gradient_of_a_mean_loss():
    # no batch norm: the mean over two equal shares of a mean loss is the mean over the batch,
    # so the averaged gradients are the full batch's (to float rounding)
    torch.manual_seed(0)
    net = nn.Sequential(nn.Conv2d(3, 6, 3, padding=1), nn.ReLU(), nn.Conv2d(6, 1, 1))
    x, y = torch.rand(8, 3, 12, 12), (torch.rand(8, 1, 12, 12) > 0.5).float()
    loss = nn.functional.binary_cross_entropy_with_logits(net(x), y)
    full = torch.autograd.grad(loss, list(net.parameters()))
    xs, ys = x.chunk(2), y.chunk(2)
    for concurrent in (True, False):
        dp = DataParallel(net, 2, concurrent=concurrent)
        grads, mean_loss = dp.gradients(
            lambda m, k: nn.functional.binary_cross_entropy_with_logits(m(xs[k]), ys[k]))
        dp.close()
        for (p, g), want in zip(grads, full):
            torch.testing.assert_close(g, want, rtol=1e-5, atol=1e-7)
        torch.testing.assert_close(mean_loss, loss.detach())


def test_networks_with_dropout_run_their_shares_on_one_thread():
    assert has_dropout(nn.Sequential(nn.Linear(2, 2), nn.Dropout(0.1)))
    assert not has_dropout(nn.Sequential(nn.Linear(2, 2), nn.Dropout(0.0)))
    dp = DataParallel(nn.Sequential(nn.Linear(2, 2), nn.Dropout(0.1)), 2)
    assert not dp.concurrent and dp._pool is None


def test_training_in_two_shares_learns_is_bit_reproducible_and_resumes_exactly(tmp_path):
    data = Discs(24, seed=0), Discs(8, seed=1)
    c = cfg(epochs=30, steps=16, lr_schedule="cosine_steps", batch_size=4, num_threads=2, data_parallel=2)
    a = train(c, *data, tmp_path / "a")
    b = train(c, *data, tmp_path / "b")
    part = train(c, *data, tmp_path / "c", max_epochs_this_call=1)
    assert part.stopped_because == "interrupted"
    train(c, *data, tmp_path / "c")
    sa, sb, sc = (load_checkpoint(p / "last.pt")["model_state"] for p in (tmp_path / "a", tmp_path / "b", tmp_path / "c"))
    assert all(torch.equal(sa[k], sb[k]) and torch.equal(sa[k], sc[k]) for k in sa)
    assert a.steps_done == 16 and a.history[-1]["train_loss"] < 0.8 * a.history[0]["train_loss"]
    # one share of 4 is not the same run: the shares really split the batch
    one = train(c.replace(data_parallel=1), *data, tmp_path / "d")
    s1 = load_checkpoint(tmp_path / "d" / "last.pt")["model_state"]
    assert not all(torch.equal(sa[k], s1[k]) for k in sa)
    assert one.steps_done == 16


def test_crops_cut_in_place_from_indexed_images_equal_crops_of_the_copied_images():
    x = torch.rand(5, 3, 40, 64)
    y = (torch.rand(5, 1, 40, 64) > 0.9).float()
    idx = torch.tensor([3, 0, 3, 4])
    a = random_crops(x[idx], y[idx], (16, 32), 0.5, torch.Generator().manual_seed(2))
    b = random_crops(x, y, (16, 32), 0.5, torch.Generator().manual_seed(2), index=idx)
    assert torch.equal(a[0], b[0]) and torch.equal(a[1], b[1])


def test_data_parallel_config_errors_and_the_segmenter_key():
    with pytest.raises(ValueError, match=r"batch_size. = 6 .*multiple of data_parallel \(4\)"):
        TrainConfig(batch_size=6, num_threads=4, data_parallel=4)
    with pytest.raises(ValueError, match=r"num_threads. = 1 .*multiple of data_parallel \(2\)"):
        TrainConfig(batch_size=8, num_threads=1, data_parallel=2)
    with pytest.raises(ValueError, match="data_parallel"):
        TrainConfig(data_parallel=0)
    # one share keeps the keys the networks had before the option existed
    assert "data_parallel" not in keyed_train_config(TrainConfig())
    assert keyed_train_config(TrainConfig(batch_size=8, num_threads=2, data_parallel=2))["data_parallel"] == 2
