"""Every global random generator round-trips through the checkpoint's JSON."""
import json
import random

import numpy as np
import pytest

from morphdev import checkpoint


def test_python_and_numpy_states_round_trip_through_json():
    random.seed(1), np.random.seed(2)
    saved = json.loads(json.dumps(checkpoint.rng_state()))
    first = (random.random(), np.random.rand(), np.random.randn())
    random.seed(9), np.random.seed(9)
    checkpoint.set_rng_state(saved)
    assert (random.random(), np.random.rand(), np.random.randn()) == first


def test_torch_state_round_trips_through_json_once_a_plugin_has_imported_torch():
    torch = pytest.importorskip("torch")
    random.seed(1), np.random.seed(2), torch.manual_seed(3)
    saved = json.loads(json.dumps(checkpoint.rng_state()))
    assert "torch" in saved
    first = (random.random(), np.random.rand(), np.random.randn(), torch.rand(2).tolist())
    random.seed(9), np.random.seed(9), torch.manual_seed(9)
    checkpoint.set_rng_state(saved)
    assert (random.random(), np.random.rand(), np.random.randn(), torch.rand(2).tolist()) == first
