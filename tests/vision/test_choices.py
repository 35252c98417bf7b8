"""The torch-free choices a vision config is checked against equal the torch modules' own."""
from afrlift.vision import choices, models, preprocess


def test_model_names_are_the_keys_of_the_model_table():
    assert choices.MODEL_NAMES == tuple(models.MODELS)


def test_median_apertures_are_the_preprocessings():
    assert preprocess.MEDIAN_KSIZES is choices.MEDIAN_KSIZES == (0, 1, 3, 5, 7)
