"""LAMMPS peri/pmb's breaking rule (perifrac.damage.lammps) against its source,
``src/PERI/pair_peri_pmb.cpp``: a bond breaks once its stretch exceeds min(s0_i, s0_j), the
limits of the last pass, and each particle's limit becomes max over its bonds intact at the
pass's start of (s00 - alpha s)."""

import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN, INTACT, UNBREAKABLE
from perifrac.damage.lammps import UNSET, lammps_breaking

S00 = 5.0e-4  # the LAMMPS PERI deck's s00 (examples/peri/in.peri.pmb)
ALPHA = 0.25  # and its alpha
DX = 1.0e-3  # m: the chain's spacing


def _chain(stretches, states=None):
    """Particles 0, 1, ..., along x, 1 mm apart, each bonded to its neighbours (CSR, both
    directions) and displaced so that bond k (between k and k + 1) has stretch
    ``stretches[k]``; returns (x, u, indptr, indices, lengths, state)."""
    n = len(stretches) + 1
    x = np.zeros((n, 3))
    x[:, 0] = DX * np.arange(n)
    u = np.zeros_like(x)
    u[1:, 0] = DX * np.cumsum(stretches)
    rows = [[j for j in (i - 1, i + 1) if 0 <= j < n] for i in range(n)]
    indptr = np.cumsum([0] + [len(r) for r in rows]).astype(np.int64)
    indices = np.array([j for r in rows for j in r], dtype=np.int64)
    lengths = np.full(indices.size, DX)
    state = np.full(indices.size, INTACT, dtype=np.int8) if states is None else states
    return x, u, indptr, indices, lengths, state


def _pass(chain, s0):
    x, u, indptr, indices, lengths, state = chain
    s0_new = np.empty(x.shape[0])
    broke = np.zeros(x.shape[0], dtype=np.int64)
    total = lammps_breaking(x, u, indptr, indices, lengths, state, s0, s0_new, S00, ALPHA, broke)
    return total, broke


def _stretch(chain, k):
    """The stretch of entry k as the kernel computes it, (|y| - |xi|) / |xi|."""
    x, u, indptr, indices, lengths, _ = chain
    i = int(np.searchsorted(indptr, k, side="right") - 1)
    j = indices[k]
    return (np.linalg.norm(x[j] + u[j] - x[i] - u[i]) - lengths[k]) / lengths[k]


def test_nothing_breaks_on_the_first_pass_and_the_limits_are_set():
    # s0 starts unset (DBL_MAX, atom_vec_peri.cpp): a bond far past s00 holds
    chain = _chain([3.0 * S00, -2.0 * S00])
    s0 = np.full(3, UNSET)
    total, _ = _pass(chain, s0)
    assert total == 0 and np.all(chain[-1] == INTACT)
    s = [_stretch(chain, k) for k in range(4)]  # entries 0->1, 1->0, 1->2, 2->1
    # s0_i = max over i's bonds of s00 - alpha s (the least stretched bond sets it)
    assert s0[0] == S00 - ALPHA * s[0]
    assert s0[1] == max(S00 - ALPHA * s[1], S00 - ALPHA * s[2])
    assert s0[2] == S00 - ALPHA * s[3]
    assert s0[2] > S00  # compressed: a higher limit


def test_a_bond_breaks_past_the_lesser_of_its_two_limits():
    s = 1.5 * S00
    for s0_pair, breaks in [((2 * S00, S00), True), ((2 * S00, 2 * S00), False)]:
        chain = _chain([s])
        total, broke = _pass(chain, np.array(s0_pair))
        # both directions judged alike: min(s0_i, s0_j) is symmetric
        assert total == (2 if breaks else 0)
        assert list(broke) == ([1, 1] if breaks else [0, 0])
        assert np.all(chain[-1] == (BROKEN if breaks else INTACT))


def test_a_stretch_equal_to_the_limit_holds():
    # LAMMPS: stretch > MIN(s0[i], s0[j]), strictly
    chain = _chain([S00])
    limit = _stretch(chain, 0)
    assert _stretch(chain, 1) == limit
    total, _ = _pass(chain, np.array([limit, limit]))
    assert total == 0
    total, _ = _pass(chain, np.array([np.nextafter(limit, 0.0)] * 2))
    assert total == 2


def test_a_bond_breaking_in_the_pass_still_sets_the_limit_and_a_broken_one_does_not():
    # bond 0-1 breaks in this pass (stretch 3 s00 > s00); its stretch still enters s0_1,
    # as in LAMMPS, where s0_new is updated after the partner is cleared
    chain = _chain([3.0 * S00, 0.5 * S00])
    s0 = np.full(3, S00)
    total, _ = _pass(chain, s0)
    assert total == 2
    s = [_stretch(chain, k) for k in range(4)]
    assert s0[0] == S00 - ALPHA * s[0]  # its only bond, broken in this very pass
    assert s0[1] == S00 - ALPHA * min(s[1], s[2])
    # the next pass: particle 0 has no bond intact at its start, its limit is unset again
    total, _ = _pass(chain, s0)
    assert total == 0
    assert s0[0] == UNSET
    assert s0[1] == S00 - ALPHA * s[2]


def test_an_unbreakable_bond_holds_but_sets_the_limit():
    states = np.full(2, UNBREAKABLE, dtype=np.int8)
    chain = _chain([10.0 * S00], states)
    s0 = np.full(2, S00)
    total, _ = _pass(chain, s0)
    assert total == 0 and np.all(states == UNBREAKABLE)
    assert s0[0] == S00 - ALPHA * _stretch(chain, 0)


def test_a_row_without_bonds_is_unset():
    # a ghost's row (or a lone particle): DBL_MAX, as LAMMPS's s0_new starts
    chain = _chain([0.0])
    x, u, indptr, indices, lengths, state = chain
    x = np.vstack([x, [[5 * DX, 0.0, 0.0]]])
    u = np.vstack([u, [[0.0, 0.0, 0.0]]])
    indptr = np.append(indptr, indptr[-1])
    s0 = np.full(3, S00)
    _pass((x, u, indptr, indices, lengths, state), s0)
    assert s0[2] == UNSET
    assert s0[0] == pytest.approx(S00, abs=1e-18)
