"""`action_masks()` of both envs (MaskablePPO's method): bool, one row per env, equal to what
stepping the env with each action does (a move is legal iff it does not end as a collision or
out of bounds)."""

from __future__ import annotations

import numpy as np
import pytest

teevtol = pytest.importorskip("teevtol")

ILLEGAL = {"collision", "out_of_bounds"}


@pytest.fixture(scope="module")
def syn():
    return teevtol.World.synthetic(shape=(12, 10, 5), n_fields=2, building_cover=0.3, seed=4)


def free_cells(world, field=0, stride=1):
    nx, ny, nz = world.grid_shape
    cells = [(i, j, k) for k in range(nz) for j in range(ny) for i in range(nx)]
    return [c for c in cells[::stride] if world.move_cost(field, c, teevtol.STAY_ACTION) is not None]


def test_vector_mask_equals_stepping_each_action(syn):
    cells = free_cells(syn, 1)
    cases = [(1, c, cells[0]) for c in cells]
    masks = teevtol.UrbanWindVectorEnv.evaluation(syn, cases).action_masks()
    assert masks.dtype == np.bool_ and masks.shape == (len(cells), teevtol.N_ACTIONS)
    for a in range(teevtol.N_ACTIONS):
        ev = teevtol.UrbanWindVectorEnv.evaluation(syn, cases)
        ev.reset()
        ev.step(np.full(len(cases), a))
        causes = ev.episode_info()["cause"]
        ended = np.asarray(ev.finished, bool)
        stepped_illegal = np.array([e and teevtol.TERMINATION_NAMES[c] in ILLEGAL for e, c in zip(ended, causes)])
        np.testing.assert_array_equal(masks[:, a], ~stepped_illegal, err_msg=f"action {a}")
    assert masks[:, teevtol.STAY_ACTION].all()
    assert (~masks).sum() > len(cells) * 5  # the ground, the faces and the boxes forbid many moves


def test_single_env_mask_and_masked_flight_never_crash(syn):
    env = teevtol.UrbanWindEnv(syn, seed=2)
    rng = np.random.default_rng(0)
    for _ in range(30):
        env.reset()
        for _ in range(40):
            m = env.action_masks()
            assert m.shape == (teevtol.N_ACTIONS,) and m.dtype == np.bool_
            _, _, term, trunc, info = env.step(int(rng.choice(np.flatnonzero(m))))
            if term or trunc:
                assert info["cause"] not in ILLEGAL
                break


def test_training_env_mask_is_the_new_origins_after_autoreset(syn):
    venv = teevtol.UrbanWindVectorEnv(syn, num_envs=64, seed=3)
    venv.reset(seed=3)
    rng = np.random.default_rng(1)
    crashes = 0
    for _ in range(60):
        m = venv.action_masks()
        acts = np.array([rng.choice(np.flatnonzero(row)) for row in m])
        _, _, term, trunc, info = venv.step(acts)
        if "episode" in info:
            causes = info["episode"]["cause"][info["_episode"]]
            crashes += sum(teevtol.TERMINATION_NAMES[c] in ILLEGAL for c in causes)
    assert crashes == 0
