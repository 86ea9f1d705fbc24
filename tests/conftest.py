"""Shared fixtures: small configurations derived from config/config.yaml."""

import copy

import numpy as np
import pytest

import afhsm


@pytest.fixture(scope="session")
def base_config():
    """The default (paper) configuration, validated."""
    return afhsm.default_config()


def make_config(base, **changes):
    """Deep copy of ``base`` with dotted-key changes, e.g. ``{"control.sigma": 0}``."""
    cfg = copy.deepcopy(base)
    for key, val in changes.items():
        node = cfg
        *parents, last = key.split(".")
        for p in parents:
            node = node[p]
        node[last] = val
    return cfg


@pytest.fixture(scope="session")
def short_config(base_config):
    """A 12 s L-shaped scenario 'short' with the paper's uncertainty and disturbance."""
    return make_config(
        base_config,
        **{
            "scenarios.short": {
                "waypoints": [[0, 0], [4, 0], [4, 4]],
                "initial_pose": [0.3, -0.2, 10.0],
                "duration": 12.0,
            },
        },
    )


@pytest.fixture(scope="session")
def nominal_config(short_config):
    """Nominal plant, no disturbance, sigma = 0: the total disturbance lambda_o is zero."""
    return make_config(
        short_config,
        **{
            "uncertainty": 0.0,
            "disturbance.bias": [0.0, 0.0, 0.0],
            "disturbance.amplitude": [0.0, 0.0, 0.0],
            "control.sigma": 0.0,
        },
    )


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
