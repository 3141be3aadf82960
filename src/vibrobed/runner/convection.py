"""Convection without a noise floor: the unbiased Ĵ², its null test and error, and the roll amplitude.

The paper's J = sqrt(Σ_r ‖J̃(r)‖²) is the norm of a time average: random cell crossings that
carry no mean flow still leave J̃(r) ≠ 0, so E[J²] = ‖μ‖² + Σ_r Var J̃(r), a positive floor that
falls only as T^(−1/2) with the number of samples T and rises with the grains' mobility.

Cut the measuring window into B consecutive blocks with mean fields m_b(r). The products of
two different blocks have no noise term when the blocks are longer than the field's
correlation time, so

    Ĵ² = Σ_{b≠c} Σ_r m_b(r)·m_c(r) / (B(B − 1)) = (B² ‖m̄‖² − Σ_b ‖m_b‖²) / (B(B − 1)),

m̄ the mean of the block fields, has E[Ĵ²] = ‖μ‖². It can be negative: average Ĵ² over seeds
(not J_u), take its error from the seed spread, and show J_u = sign(Ĵ²) sqrt(‖Ĵ²‖) in J's units.

* :func:`sign_flip_p`: under "no mean flow" each block's field is symmetric in distribution, so
  flipping the signs of whole blocks gives Ĵ²'s null distribution (all 2^B patterns, exact);
  the p-value is the share of patterns whose Ĵ² is at least the observed one.
* :func:`jackknife`: the jackknife standard error of an estimator over blocks (leave one
  block out); for Ĵ² (``J2_u_sem``) and for the paper's J (``J_block_sem``).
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


def unbiased_J2(blocks: np.ndarray) -> float:
    """Ĵ² from block mean fields ``blocks`` (B, ...) [field units²]; nan for B < 2."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    if n < 2:
        return math.nan
    flat = b.reshape(n, -1)
    total = flat.sum(axis=0)
    return float((total @ total - np.einsum("ij,ij->", flat, flat)) / (n * (n - 1)))


def signed_sqrt(x: float) -> float:
    """sign(x) sqrt(‖x‖): J_u from Ĵ² (nan stays nan)."""
    return math.copysign(math.sqrt(abs(x)), x) if math.isfinite(x) else math.nan


def sign_flip_p(blocks: np.ndarray) -> float:
    """The exact sign-flip p-value of "no mean flow" for Ĵ² of ``blocks`` (B, ...): the share of the
    2^B sign patterns (one fixed by symmetry: 2^(B−1) distinct values) whose Ĵ² ≥ the observed one."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    if n < 2:
        return math.nan
    flat = b.reshape(n, -1)
    gram = flat @ flat.T  # Ĵ²(s) = (sᵀ G s − tr G) / (B(B − 1))
    off = gram.sum() - np.trace(gram)
    signs = np.array(list(itertools.product((1.0, -1.0), repeat=n - 1)))
    signs = np.hstack([np.ones((signs.shape[0], 1)), signs])
    stats = np.einsum("ki,ij,kj->k", signs, gram, signs) - np.trace(gram)
    return float(np.mean(stats >= off - 1e-12 * abs(off)))  # the observed pattern counts (round-off aside)


def jackknife(blocks: np.ndarray, estimator, weights: np.ndarray | None = None) -> float:
    """Jackknife standard error over blocks: sqrt((B − 1)/B Σ_b (θ_(−b) − θ̄)²), θ_(−b) the estimator of the
    blocks without b. ``estimator(blocks, weights)`` takes the remaining blocks and their weights."""
    b = np.asarray(blocks, dtype=np.float64)
    n = b.shape[0]
    if n < 3:
        return math.nan
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64)
    theta = np.array([estimator(np.delete(b, i, axis=0), np.delete(w, i)) for i in range(n)])
    return float(math.sqrt((n - 1) / n * np.sum((theta - theta.mean()) ** 2)))


def J_of_blocks(blocks: np.ndarray, weights: np.ndarray) -> float:
    """The paper's J of the window made of ``blocks`` (mean fields) with ``weights`` (their samples)."""
    m = np.tensordot(weights, blocks, axes=1) / np.sum(weights)
    return float(np.sqrt(np.sum(m**2)))


def J2_of_blocks(blocks: np.ndarray, weights: np.ndarray) -> float:
    return unbiased_J2(blocks)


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
    that the blocks outlast the field's correlation time), ``roll`` and ``roll_sem`` (the B blocks' spread)."""
    nan = dict.fromkeys(("J2_u", "J_u", "J2_u_p", "J2_u_sem", "J2_u_2B", "roll", "roll_sem"), math.nan)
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
        "J2_u_2B": unbiased_J2(fine), "roll": roll_amplitude(whole),
        "roll_sem": float(np.std(rolls, ddof=1) / math.sqrt(len(rolls))) if len(rolls) > 1 else math.nan,
    }
