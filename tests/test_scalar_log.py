"""ScalarLog writes TensorBoard event files that TensorBoard's own reader reads back."""
import pytest

from afrlift.scalar_log import ScalarLog, read_scalars

pytest.importorskip("tensorboard")


def test_scalars_round_trip(tmp_path):
    with ScalarLog(tmp_path / "tb") as log:
        assert log.enabled
        for step, value in enumerate([0.5, 0.25, 0.125]):
            log.add("segmenter/train_loss", value, step)
        log.add("a3c/success_rate", 1.0, 7)
    scalars = read_scalars(tmp_path / "tb")
    assert scalars["segmenter/train_loss"] == [(0, 0.5), (1, 0.25), (2, 0.125)]
    assert scalars["a3c/success_rate"] == [(7, 1.0)]


def test_without_a_directory_nothing_is_written(tmp_path):
    log = ScalarLog(None)
    assert not log.enabled
    log.add("x", 1.0, 0)
    log.close()
    assert list(tmp_path.iterdir()) == []
