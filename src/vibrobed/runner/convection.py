"""Convection without a noise floor: the unbiased Ĵ², its null test and error, and the roll amplitude.

The paper's J = sqrt(Σ_r ‖J̃(r)‖²) is the norm of a time average: random cell crossings that
carry no mean flow still leave J̃(r) ≠ 0, so E[J²] = ‖μ‖² + Σ_r Var J̃(r), a positive floor that
falls only as T^(−1/2) with the number of samples T and rises with the grains' mobility.

Cut the measuring window into B consecutive blocks with mean fields m_b(r). The products of
two different blocks have no noise term when the blocks are longer than the field's
correlation time. Neighbouring blocks are not: a grain caged at a cell boundary crosses it
back and forth, its displacement over a block is a difference of bounded positions, and the
displacements of two adjacent blocks share the position between them, so their product has
expectation −Var(x) per grain. Over all pairs that leaves a negative bias ≈ −2 Σ Var/(B − 1),
the larger the more grains rattle (and twice as large with twice the blocks). Pairs at least
one block apart (``GAP`` = 2 blocks between their places in time) share no end point, so

    Ĵ² = Σ_(b, c two or more blocks apart) Σ_r m_b(r)·m_c(r) / ((B − 1)(B − 2)),

m̄ the mean of the block fields, has E[Ĵ²] = ‖μ‖² once the cages forget their positions over
a block (20 periods). It can be negative: average Ĵ² over seeds (not J_u), take its error from
the seed spread, and show J_u = sign(Ĵ²) sqrt(‖Ĵ²‖) in J's units.

* :func:`sign_flip_p`: under "no mean flow" each block's field is symmetric in distribution, so
  flipping the signs of whole blocks gives Ĵ²'s null distribution (all 2^B patterns, exact);
  the p-value is the share of patterns whose Ĵ² is at least the observed one.
* :func:`jackknife`: the jackknife standard error of an estimator over blocks (leave one
  block out, the others keeping their places in time); for Ĵ² (``J2_u_sem``) and for the
  paper's J (``J_block_sem``).
* :func:`roll_amplitude`: a signed, linear observable, the projection of the vertical flux onto
  the two-roll mode φ(x) = −cos(2π x/L) (normalised over the columns, Σ φ² = 1), summed over
  the height: ``roll`` = Σ_{x,z} φ(x) J̃_z(x, z). R > 0 when grains rise in the centre and fall
  at the side walls (the rolls the paper shows), R < 0 for the opposite sense. Linear in the
  field, its seed mean is unbiased. φ is symmetric under the mirror x → L − x, so a mirrored
  bed has the same R (the mirror turns each roll's sense, not the pattern's).

See docs/model.md, "Observables".
"""

from __future__ import annotations

import itertools
import math

import numpy as np

GAP = 2  # Ĵ² pairs blocks at least this far apart: adjacent ones share an end point (see above)


def _pair_mask(index: np.ndarray, gap: int) -> np.ndarray:
    return np.abs(index[:, None] - index[None, :]) >= gap


def unbiased_J2(blocks: np.ndarray, gap: int = GAP, index: np.ndarray | None = None) -> float:
    """Ĵ² from block mean fields ``blocks`` (B, ...) [field units²]: the mean of Σ_r m_b·m_c over the ordered
    pairs of blocks whose places in time (``index``, default 0…B−1) are at least ``gap`` apart (``gap`` = 1: all
    distinct pairs); nan where no pair is."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    idx = np.arange(n) if index is None else np.asarray(index)
    mask = _pair_mask(idx, gap)
    if n < 2 or not mask.any():
        return math.nan
    flat = b.reshape(n, -1)
    return float(np.sum((flat @ flat.T)[mask]) / mask.sum())


def signed_sqrt(x: float) -> float:
    """sign(x) sqrt(‖x‖): J_u from Ĵ² (nan stays nan)."""
    return math.copysign(math.sqrt(abs(x)), x) if math.isfinite(x) else math.nan


def sign_flip_p(blocks: np.ndarray, gap: int = GAP) -> float:
    """The exact sign-flip p-value of "no mean flow" for Ĵ² of ``blocks`` (B, ...): the share of the
    2^B sign patterns (one fixed by symmetry: 2^(B−1) distinct values) whose Ĵ² ≥ the observed one."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    mask = _pair_mask(np.arange(n), gap)
    if n < 2 or not mask.any():
        return math.nan
    flat = b.reshape(n, -1)
    gram = np.where(mask, flat @ flat.T, 0.0)  # Ĵ²(s) ∝ sᵀ G s over the paired blocks
    observed = gram.sum()
    signs = np.array(list(itertools.product((1.0, -1.0), repeat=n - 1)))
    signs = np.hstack([np.ones((signs.shape[0], 1)), signs])
    stats = np.einsum("ki,ij,kj->k", signs, gram, signs)
    return float(np.mean(stats >= observed - 1e-12 * abs(observed)))  # the observed pattern counts (round-off aside)


def jackknife(blocks: np.ndarray, estimator, weights: np.ndarray | None = None) -> float:
    """Jackknife standard error over blocks: sqrt((B − 1)/B Σ_b (θ_(−b) − θ̄)²), θ_(−b) the estimator of the
    blocks without b. ``estimator(blocks, weights, index)`` takes the remaining blocks, their weights and their
    places in time (so that leaving a block out makes no new neighbours)."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    if n < 3:
        return math.nan
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64)
    idx = np.arange(n)
    theta = np.array([estimator(np.delete(b, i, axis=0), np.delete(w, i), np.delete(idx, i)) for i in range(n)])
    return float(math.sqrt((n - 1) / n * np.sum((theta - theta.mean()) ** 2)))


def J_of_blocks(blocks: np.ndarray, weights: np.ndarray, index: np.ndarray | None = None) -> float:
    """The paper's J of the window made of ``blocks`` (mean fields) with ``weights`` (their samples)."""
    m = np.tensordot(weights, blocks, axes=1) / np.sum(weights)
    return float(np.sqrt(np.sum(m**2)))


def J2_of_blocks(blocks: np.ndarray, weights: np.ndarray, index: np.ndarray | None = None) -> float:
    return unbiased_J2(blocks, index=index)


def roll_mode(nx: int) -> np.ndarray:
    """φ(x) = −cos(2π x/L) at the centres of ``nx`` columns, normalised to Σ φ² = 1."""
    x = (np.arange(nx) + 0.5) / nx
    phi = -np.cos(2.0 * np.pi * x)
    norm = np.sqrt(np.sum(phi**2))
    return phi / norm if norm > 0 else phi


def roll_amplitude(field: np.ndarray) -> float:
    """R = Σ_{x,z} φ(x) J̃_z(x, z) of a flux field (2, nx, nz) [the field's units]."""
    f = np.asarray(field, dtype=np.float64)
    return float(np.sum(roll_mode(f.shape[1])[:, None] * f[1]))


def merge_pairs(sums: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Adjacent pairs of fine blocks (sums (2B, ...), counts (2B,)) merged into B blocks: (means, counts)."""
    n = sums.shape[0] // 2
    s = sums[: 2 * n].reshape(n, 2, *sums.shape[1:]).sum(axis=1)
    c = counts[: 2 * n].reshape(n, 2).sum(axis=1)
    return s / c.reshape(-1, *([1] * (s.ndim - 1))), c


def estimators(sums: np.ndarray, counts: np.ndarray) -> dict[str, float]:
    """The run's unbiased-J keys from its fine blocks' field sums (2B, 2, nx, nz) and sample counts (2B,):
    ``J2_u``, ``J_u``, ``J2_u_p``, ``J2_u_sem`` on B merged blocks, ``J2_u_2B`` on the 2B fine ones (the check
    that the blocks outlast the field's correlation time), ``J2_u_gap`` (the pairs' least distance in blocks, which
    names the estimator), ``roll`` and ``roll_sem`` (the B blocks' spread). Ĵ² needs B ≥ 3 blocks (nan below)."""
    nan = dict.fromkeys(("J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "roll", "roll_sem"), math.nan)
    nan["J2_u_gap"] = GAP
    counts = np.asarray(counts, dtype=np.float64)
    if sums.shape[0] < 4 or np.any(counts <= 0):
        return nan
    means, c = merge_pairs(sums, counts)
    fine = sums / counts.reshape(-1, 1, 1, 1)
    j2 = unbiased_J2(means)
    rolls = np.array([roll_amplitude(m) for m in means])
    whole = np.tensordot(counts, fine, axes=1) / counts.sum()
    return {
        "J2_u": j2, "J_u": signed_sqrt(j2), "J2_u_p": sign_flip_p(means), "J2_u_sem": jackknife(means, J2_of_blocks, c),
        "J2_u_2B": unbiased_J2(fine), "J2_u_gap": GAP, "roll": roll_amplitude(whole),
        "roll_sem": float(np.std(rolls, ddof=1) / math.sqrt(len(rolls))) if len(rolls) > 1 else math.nan,
    }
