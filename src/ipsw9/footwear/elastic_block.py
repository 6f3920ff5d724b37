"""Elastic-block feasibility study of section 2.4: Navier equations on the unit square.

The block ``0 <= x, y <= 1`` is clamped on top (``u = v = 0`` at ``y = 1``), traction-free on the
sides ``x = 0, 1`` and driven on the bottom ``y = 0`` by one of three displacement cases
(Figure 2.4):

* ``shear``:       ``u = c, v = 0``       (case 1)
* ``compression``: ``u = 0, v = a``       (case 2)
* ``ramp``:        ``u = 0, v = b x``     (case 3)

The displacements solve the plane-strain Navier equations (2.2)-(2.3)

    (lam + 2 mu) u_xx + mu u_yy + (lam + mu) v_xy + f_x = 0
    mu v_xx + (lam + 2 mu) v_yy + (lam + mu) u_xy + f_y = 0

(body force ``f`` only for manufactured-solution checks), discretised by second-order central
differences on ``(n + 1) x (n + 1)`` nodes (``n`` intervals, ``h = 1/n``).  Side rows impose the
traction condition with second-order one-sided ``x`` differences.  The *standard* side condition
is ``sigma_xx = (lam + 2 mu) u_x + lam v_y = 0`` and ``sigma_xy = mu (u_y + v_x) = 0``; the
chapter's printed (2.4) has ``lam + mu`` in place of ``lam + 2 mu`` and is available as
``side="literal"``.  The forces on the top boundary are the integrals (2.5)-(2.7)

    F_y = int sigma_yy dx,  F_x = int sigma_xy dx,  M = int x sigma_yy dx

with the trapezoidal rule.  Units are those of the Lamé constants (force per unit length of
boundary in 2-D; the chapter's ``lam = 1, mu = 1/2`` are dimensionless).

An independent bilinear (Q1) finite-element solve with forces as nodal reactions is in
:func:`fe_force_response_matrix`.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd
import scipy.sparse as sp
import scipy.sparse.linalg as spla

Side = Literal["standard", "literal"]
CASES = ("shear", "compression", "ramp")
FORCES = ("F_y", "F_x", "M")

#: The chapter's printed matrix (section 2.4): rows F_y (normal), F_x (tangential), M;
#: columns the shear, compression and ramp cases; and its printed 2-norm condition number.
CHAPTER_A = np.array([[-0.0053, 0.5768, 0.2845],
                      [-0.0147, 0.0041, -0.0099],
                      [0.0112, 0.2845, 0.1426]])
CHAPTER_COND = 147.7


@dataclass(frozen=True)
class BlockSolution:
    """Nodal displacements of one solve: ``u[j, i]``, ``v[j, i]`` at ``x = i h``, ``y = j h``."""

    u: np.ndarray  # (n+1, n+1)
    v: np.ndarray  # (n+1, n+1)
    h: float


def _node(n: int, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    return j * (n + 1) + i


class NavierFD:
    """Second-order finite-difference operator of (2.2)-(2.4) on an ``n x n``-interval grid.

    Unknowns are interleaved ``(u, v)`` per node (node ``k = j (n+1) + i``) so the sparse LU has a
    narrow band.  The matrix is factorised once; each solve is a back-substitution, so the three
    cases of Figure 2.4 cost one factorisation.

    Parameters
    ----------
    n : number of grid intervals per side (the chapter's "50 x 50 grid").
    lam, mu : Lamé constants.
    side : ``"standard"`` traction-free sides or the chapter's ``"literal"`` (2.4).
    """

    def __init__(self, n: int = 50, lam: float = 1.0, mu: float = 0.5,
                 side: Side = "standard") -> None:
        if n < 4:
            raise ValueError(f"n must be >= 4 grid intervals, got {n}")
        if mu <= 0 or lam + mu <= 0:
            raise ValueError(f"Lamé constants must satisfy mu > 0, lam + mu > 0; got {lam}, {mu}")
        if side not in ("standard", "literal"):
            raise ValueError(f"side must be 'standard' or 'literal', got {side!r}")
        self.n, self.lam, self.mu, self.side = int(n), float(lam), float(mu), side
        self.h = 1.0 / self.n
        # MMD on A^T + A: 4-5x faster and 40% less fill than COLAMD at n = 200
        # (benchmarks/footwear_elastic.py), which keeps the n = 400 grid in the default run.
        self._lu = spla.splu(self._assemble().tocsc(), permc_spec="MMD_AT_PLUS_A")

    # -- assembly -------------------------------------------------------------------------
    def _assemble(self) -> sp.coo_matrix:
        n, lam, mu = self.n, self.lam, self.mu
        rows: list[np.ndarray] = []
        cols: list[np.ndarray] = []
        vals: list[np.ndarray] = []

        def add(r: np.ndarray, c: np.ndarray, w: float | np.ndarray) -> None:
            rows.append(r)
            cols.append(c)
            vals.append(np.broadcast_to(np.asarray(w, dtype=float), r.shape))

        ii, jj = np.meshgrid(np.arange(1, n), np.arange(1, n))
        i, j = ii.ravel(), jj.ravel()
        k = _node(n, i, j)
        ru, rv = 2 * k, 2 * k + 1
        # Interior rows scaled by h^2: (2.2) for u and (2.3) for v.
        for r, own, other, cxx, cyy in ((ru, 0, 1, lam + 2 * mu, mu), (rv, 1, 0, mu, lam + 2 * mu)):
            add(r, 2 * k + own, -2 * cxx - 2 * cyy)
            add(r, 2 * _node(n, i + 1, j) + own, cxx)
            add(r, 2 * _node(n, i - 1, j) + own, cxx)
            add(r, 2 * _node(n, i, j + 1) + own, cyy)
            add(r, 2 * _node(n, i, j - 1) + own, cyy)
            q = (lam + mu) / 4.0
            add(r, 2 * _node(n, i + 1, j + 1) + other, q)
            add(r, 2 * _node(n, i - 1, j - 1) + other, q)
            add(r, 2 * _node(n, i + 1, j - 1) + other, -q)
            add(r, 2 * _node(n, i - 1, j + 1) + other, -q)

        # Side rows (scaled by h): sigma_xx-type row for u, sigma_xy row for v.
        cxx = lam + 2 * mu if self.side == "standard" else lam + mu
        j = np.arange(1, n)
        for i0, s in ((0, 1), (n, -1)):
            i = np.full_like(j, i0)
            k = _node(n, i, j)
            ru, rv = 2 * k, 2 * k + 1
            # d/dx one-sided, second order: s*(-3 f0 + 4 f1 - f2)/(2h), s = +1 at x=0, -1 at x=1
            for off, w in ((0, -1.5), (1, 2.0), (2, -0.5)):
                kk = _node(n, i + s * off, j)
                add(ru, 2 * kk, s * w * cxx)          # (lam+2mu) u_x
                add(rv, 2 * kk + 1, s * w * mu)       # mu v_x
            # d/dy central along the side
            add(ru, 2 * _node(n, i, j + 1) + 1, 0.5 * lam)   # lam v_y
            add(ru, 2 * _node(n, i, j - 1) + 1, -0.5 * lam)
            add(rv, 2 * _node(n, i, j + 1), 0.5 * mu)        # mu u_y
            add(rv, 2 * _node(n, i, j - 1), -0.5 * mu)

        # Dirichlet rows on top and bottom (corners included).
        i = np.arange(n + 1)
        for j0 in (0, n):
            k = _node(n, i, np.full_like(i, j0))
            add(2 * k, 2 * k, 1.0)
            add(2 * k + 1, 2 * k + 1, 1.0)

        m = 2 * (n + 1) ** 2
        return sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(m, m))

    # -- solving --------------------------------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        """Node coordinates along one side, shape ``(n+1,)``."""
        return np.linspace(0.0, 1.0, self.n + 1)

    def rhs(self, bottom: tuple[np.ndarray, np.ndarray],
            top: tuple[np.ndarray, np.ndarray] | None = None,
            body: tuple[np.ndarray, np.ndarray] | None = None,
            traction: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Right-hand side for given boundary data.

        Parameters
        ----------
        bottom, top : ``(u, v)`` displacements along ``y = 0`` / ``y = 1``, each ``(n+1,)``
            (top defaults to the clamp ``u = v = 0``).
        body : body force ``(f_x, f_y)`` at the nodes, each ``(n+1, n+1)`` indexed ``[j, i]``.
        traction : side tractions ``{"left": (n+1, 2), "right": (n+1, 2)}`` (``t = sigma . n``
            with the outward normal); default traction-free.
        """
        n, h = self.n, self.h
        b = np.zeros(2 * (n + 1) ** 2)
        i = np.arange(n + 1)
        for j0, data in ((0, bottom), (n, top)):
            if data is None:
                continue
            k = _node(n, i, np.full_like(i, j0))
            b[2 * k], b[2 * k + 1] = data[0], data[1]
        if body is not None:
            ii, jj = np.meshgrid(np.arange(1, n), np.arange(1, n))
            k = _node(n, ii.ravel(), jj.ravel())
            b[2 * k] = -h * h * body[0][1:n, 1:n].ravel()
            b[2 * k + 1] = -h * h * body[1][1:n, 1:n].ravel()
        if traction is not None:
            j = np.arange(1, n)
            for name, i0, s in (("left", 0, -1.0), ("right", n, 1.0)):
                t = traction[name]
                k = _node(n, np.full_like(j, i0), j)
                # rows hold h*sigma_xx and h*sigma_xy; t = s*(sigma_xx, sigma_xy)
                b[2 * k] = h * s * t[j, 0]
                b[2 * k + 1] = h * s * t[j, 1]
        return b

    def solve(self, rhs: np.ndarray) -> BlockSolution | list[BlockSolution]:
        """Back-substitute one RHS ``(m,)`` or several ``(m, k)``."""
        z = self._lu.solve(np.asarray(rhs, dtype=float))
        n1 = self.n + 1
        if z.ndim == 1:
            return BlockSolution(z[0::2].reshape(n1, n1), z[1::2].reshape(n1, n1), self.h)
        return [BlockSolution(z[0::2, c].reshape(n1, n1), z[1::2, c].reshape(n1, n1), self.h)
                for c in range(z.shape[1])]

    def solve_cases(self, a: float = 0.5, b: float = 0.5, c: float = 0.5) -> list[BlockSolution]:
        """Solutions of the three bottom cases of Figure 2.4 (shear ``c``, compression ``a``,
        ramp ``b x``), in that order."""
        x, z = self.x, np.zeros(self.n + 1)
        cols = [self.rhs((np.full_like(x, c), z)), self.rhs((z, np.full_like(x, a))),
                self.rhs((z, b * x))]
        out = self.solve(np.column_stack(cols))
        assert isinstance(out, list)
        return out


def boundary_forces(sol: BlockSolution, lam: float, mu: float, *, boundary: str = "top",
                    one_sided_order: int = 2, divide_by_h: bool = True,
                    quadrature: str = "trapezoid") -> np.ndarray:
    """Forces (2.5)-(2.7) ``[F_y, F_x, M]`` on the top (``y = 1``) or bottom (``y = 0``) edge.

    ``F_y = int sigma_yy dx``, ``F_x = int sigma_xy dx``, ``M = int x sigma_yy dx`` (moment about
    ``x = 0``).  The normal derivative uses a one-sided difference of the given order (2: design
    order; 1: the crude two-point difference).  ``divide_by_h=False`` and ``quadrature="sum"``
    (plain sum without ``dx``) exist only to test readings of the chapter's numbers.
    """
    u, v, h = sol.u, sol.v, sol.h
    if boundary == "top":
        rows, s = (-1, -2, -3), 1.0
    elif boundary == "bottom":
        rows, s = (0, 1, 2), -1.0
    else:
        raise ValueError(f"boundary must be 'top' or 'bottom', got {boundary!r}")
    w = (1.5, -2.0, 0.5) if one_sided_order == 2 else (1.0, -1.0, 0.0)
    d = h if divide_by_h else 1.0

    def ddy(f: np.ndarray) -> np.ndarray:
        return s * (w[0] * f[rows[0]] + w[1] * f[rows[1]] + w[2] * f[rows[2]]) / d

    def ddx(f: np.ndarray) -> np.ndarray:
        return np.gradient(f[rows[0]], h, edge_order=2) * (h / d)

    syy = (lam + 2 * mu) * ddy(v) + lam * ddx(u)
    sxy = mu * (ddy(u) + ddx(v))
    x = np.linspace(0.0, 1.0, u.shape[1])
    if quadrature == "trapezoid":
        integ = lambda f: np.trapezoid(f, x)  # noqa: E731
    elif quadrature == "sum":
        integ = np.sum
    else:
        raise ValueError(f"quadrature must be 'trapezoid' or 'sum', got {quadrature!r}")
    return np.array([integ(syy), integ(sxy), integ(x * syy)])


def cond2(A: np.ndarray) -> float:
    """2-norm condition number: ratio of the largest to the smallest singular value."""
    s = np.linalg.svd(np.asarray(A, dtype=float), compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def force_response_matrix(n: int = 50, lam: float = 1.0, mu: float = 0.5, a: float = 0.5,
                          b: float = 0.5, c: float = 0.5, *, side: Side = "standard",
                          **force_options: object) -> tuple[np.ndarray, float]:
    """The 3x3 force-response matrix ``A`` of section 2.4 and its 2-norm condition number.

    Rows: ``F_y`` (normal), ``F_x`` (tangential), ``M`` at the top boundary, (2.5)-(2.7);
    columns: shear ``u = c``, compression ``v = a``, ramp ``v = b x`` at the bottom.

    Returns
    -------
    A : (3, 3) array; cond : ``sigma_max / sigma_min`` of ``A``.
    """
    op = NavierFD(n, lam, mu, side)
    sols = op.solve_cases(a, b, c)
    A = np.column_stack([boundary_forces(s, lam, mu, **force_options) for s in sols])  # type: ignore[arg-type]
    return A, cond2(A)


def reciprocity_matrix(A: np.ndarray) -> np.ndarray:
    """Generalised bottom stiffness ``K = P A`` that Betti's theorem makes symmetric.

    With generalised bottom displacements ``q = (c, a, b)`` (modes ``(1, 0)``, ``(0, 1)``,
    ``(0, x)``) the work-conjugate bottom forces are ``(int t_x, int t_y, int x t_y)``.  Force and
    moment balance of the block turn them into top quantities: ``-F_x``, ``-F_y`` and
    ``F_x - M`` (moment about ``(0, 0)``; ``F_x`` acts with lever arm 1).  For equal amplitudes
    ``a = b = c`` the matrix ``K`` is symmetric positive definite (strain energy
    ``q^T K q / 2 > 0``).
    """
    P = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, -1.0]])
    return P @ np.asarray(A, dtype=float)


# -- grid convergence -----------------------------------------------------------------------
@dataclass
class ConvergenceResult:
    """Grid study of ``A(n)``: observed order per entry and a Richardson estimate.

    ``order[r, c] = log2(|A_{n1} - A_{n2}| / |A_{n2} - A_{n3}|)`` from the three finest grids
    (``NaN`` where the differences are at round-off, e.g. entries that vanish by symmetry);
    ``richardson = A_{n3} + (A_{n3} - A_{n2}) / (2^p - 1)`` with ``p`` the observed order of the
    entry clipped to ``[0.5, 4]`` (1 where undefined).
    """

    ns: list[int]
    A: np.ndarray        # (len(ns), 3, 3)
    cond: np.ndarray     # (len(ns),)
    order: np.ndarray    # (3, 3)
    richardson: np.ndarray  # (3, 3)
    seconds: list[float]

    def summary_frame(self) -> pd.DataFrame:
        """One row per force and case: ``force, case, A_finest, richardson, order,
        error_estimate`` (index ``(force, case)``)."""
        idx = pd.MultiIndex.from_product([FORCES, CASES], names=["force", "case"])
        return pd.DataFrame({"A_finest": self.A[-1].ravel(), "richardson": self.richardson.ravel(),
                             "order": self.order.ravel(),
                             "error_estimate": self.error_estimate.ravel()}, index=idx)

    @property
    def richardson_cond(self) -> float:
        return cond2(self.richardson)

    @property
    def error_estimate(self) -> np.ndarray:
        """Estimated error of the finest grid, ``|A_finest - richardson|`` (3, 3); the
        Richardson estimate itself is good to a fraction of this when the order is steady."""
        return np.abs(self.A[-1] - self.richardson)

    @property
    def order_spread(self) -> np.ndarray:
        """Change of the observed order between the coarser and finer grid triples (3, 3);
        NaN with only three grids.  Small values mean the asymptotic range is reached."""
        if len(self.ns) < 4:
            return np.full((3, 3), np.nan)
        return np.abs(observed_order(self.A[-4], self.A[-3], self.A[-2]) - self.order)


def observed_order(A1: np.ndarray, A2: np.ndarray, A3: np.ndarray, ratio: float = 2.0,
                   atol: float = 1e-11) -> np.ndarray:
    """Observed convergence order from three grids refined by ``ratio`` (elementwise)."""
    d12, d23 = np.abs(A1 - A2), np.abs(A2 - A3)
    ok = (d12 > atol) & (d23 > atol)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log(d12 / d23) / np.log(ratio)
    return np.where(ok, p, np.nan)


def grid_convergence(ns: list[int], lam: float = 1.0, mu: float = 0.5, a: float = 0.5,
                     b: float = 0.5, c: float = 0.5, side: Side = "standard") -> ConvergenceResult:
    """Solve on grids ``ns`` (each twice the previous) and estimate orders and the limit."""
    ns = sorted(int(k) for k in ns)
    if len(ns) < 3 or any(ns[k + 1] != 2 * ns[k] for k in range(len(ns) - 1)):
        raise ValueError(f"need at least three grids, each twice the previous; got {ns}")
    mats, secs = [], []
    for k in ns:
        t0 = time.perf_counter()
        mats.append(force_response_matrix(k, lam, mu, a, b, c, side=side)[0])
        secs.append(time.perf_counter() - t0)
    A = np.array(mats)
    p = observed_order(A[-3], A[-2], A[-1])
    pe = np.where(np.isfinite(p), np.clip(p, 0.5, 4.0), 1.0)
    rich = A[-1] + (A[-1] - A[-2]) / (2.0 ** pe - 1.0)
    return ConvergenceResult(ns, A, np.array([cond2(m) for m in A]), p, rich, secs)


# -- independent check: bilinear finite elements --------------------------------------------
Element = Literal["q1", "bbar"]
ELEMENTS = ("q1", "bbar")


def _q1_element_stiffness(lam: float, mu: float, element: Element = "q1") -> np.ndarray:
    """8x8 plane-strain stiffness of a square bilinear element (independent of its size).

    Local node order (0,0), (1,0), (1,1), (0,1); dofs ``(u, v)`` interleaved.  The material
    matrix splits as ``D = lam m m^T + mu diag(2, 2, 1)`` (``m = (1, 1, 0)``): ``element="q1"``
    integrates both parts with 2x2 Gauss points (full integration, which locks volumetrically as
    ``nu -> 1/2``: the element cannot deform at constant volume except in a few modes);
    ``"bbar"`` integrates the volumetric ``lam`` part at the centroid only (selective reduced
    integration, identical for a parallelogram to the B-bar element with the element-mean
    dilatation of Hughes 1980, i.e. the mixed Q1/P0 element), which does not lock.
    """
    if element not in ELEMENTS:
        raise ValueError(f"element must be one of {ELEMENTS}, got {element!r}")
    D_dev = mu * np.diag([2.0, 2.0, 1.0])
    D_vol = lam * np.outer([1.0, 1.0, 0.0], [1.0, 1.0, 0.0])
    xi_n = np.array([-1.0, 1.0, 1.0, -1.0])
    eta_n = np.array([-1.0, -1.0, 1.0, 1.0])

    def strain(xi: float, eta: float) -> np.ndarray:
        # derivatives w.r.t. physical x, y for an element of side h: dN/dx = dN/dxi * 2/h;
        # with the Jacobian determinant h^2/4 the h cancels, so use h = 2 (reference square).
        dNx = 0.25 * xi_n * (1 + eta * eta_n)
        dNy = 0.25 * eta_n * (1 + xi * xi_n)
        B = np.zeros((3, 8))
        B[0, 0::2], B[1, 1::2] = dNx, dNy
        B[2, 0::2], B[2, 1::2] = dNy, dNx
        return B

    g = 1.0 / np.sqrt(3.0)
    Ke = np.zeros((8, 8))
    for xi, eta in itertools.product((-g, g), (-g, g)):
        B = strain(xi, eta)
        Ke += B.T @ (D_dev + (D_vol if element == "q1" else 0.0)) @ B
    if element == "bbar":
        B0 = strain(0.0, 0.0)
        Ke += 4.0 * B0.T @ D_vol @ B0  # one point, weight = area of the reference square
    return Ke


def _element_dofs(n: int) -> np.ndarray:
    """(n^2, 8) global dofs of each square element, local node order of the element matrix."""
    ei, ej = np.meshgrid(np.arange(n), np.arange(n))
    ei, ej = ei.ravel(), ej.ravel()
    nodes = np.stack([_node(n, ei, ej), _node(n, ei + 1, ej), _node(n, ei + 1, ej + 1),
                      _node(n, ei, ej + 1)], axis=1)              # (ne, 4)
    return np.stack([2 * nodes, 2 * nodes + 1], axis=2).reshape(-1, 8)  # (ne, 8)


def fe_stiffness(n: int, lam: float, mu: float, element: Element = "q1") -> sp.csr_matrix:
    """Assembled stiffness of the unit block on ``n x n`` square elements, ``(2 (n+1)^2,)^2``
    (dofs interleaved per node ``k = j (n+1) + i`` as in :class:`NavierFD`)."""
    n1 = n + 1
    Ke = _q1_element_stiffness(lam, mu, element)
    dofs = _element_dofs(n)
    r = np.repeat(dofs, 8, axis=1).ravel()
    cidx = np.tile(dofs, (1, 8)).ravel()
    return sp.coo_matrix((np.tile(Ke.ravel(), len(dofs)), (r, cidx)),
                         shape=(2 * n1 * n1,) * 2).tocsr()


def fe_force_response_matrix(n: int = 50, lam: float = 1.0, mu: float = 0.5, a: float = 0.5,
                             b: float = 0.5, c: float = 0.5, *, element: Element = "q1"
                             ) -> tuple[np.ndarray, float]:
    """Same ``A`` as :func:`force_response_matrix` by bilinear finite elements on ``n x n``
    squares, with the top forces as nodal reactions ``R = (K U)_top`` (no derivative of the
    solution is taken, so this check shares no discretisation with the FD scheme).

    ``element``: ``"q1"`` full integration (locks as ``nu -> 1/2``) or ``"bbar"`` (locking
    free; see :func:`_q1_element_stiffness`).  Side tractions vanish naturally (standard
    condition only).  Returns ``(A, cond)``.
    """
    n1 = n + 1
    K = fe_stiffness(n, lam, mu, element)
    x = np.linspace(0.0, 1.0, n1)
    i = np.arange(n1)
    bot, top = _node(n, i, np.zeros_like(i)), _node(n, i, np.full_like(i, n))
    fixed = np.concatenate([2 * bot, 2 * bot + 1, 2 * top, 2 * top + 1])
    free = np.setdiff1d(np.arange(2 * n1 * n1), fixed)
    z = np.zeros(n1)
    cases = [(np.full(n1, c), z), (z, np.full(n1, a)), (z, b * x)]
    Ufix = np.zeros((len(fixed), 3))
    for col, (ub, vb) in enumerate(cases):
        Ufix[:, col] = np.concatenate([ub, vb, z, z])
    Kff = K[free][:, free].tocsc()
    Kfc = K[free][:, fixed]
    Ufree = spla.splu(Kff, permc_spec="MMD_AT_PLUS_A").solve(-(Kfc @ Ufix))
    U = np.zeros((2 * n1 * n1, 3))
    U[free], U[fixed] = Ufree, Ufix
    R = K[np.concatenate([2 * top, 2 * top + 1])] @ U            # (2 n1, 3)
    Rx, Ry = R[:n1], R[n1:]
    A = np.vstack([Ry.sum(axis=0), Rx.sum(axis=0), x @ Ry])
    return A, cond2(A)


def divergence_free_solution(x: np.ndarray, y: np.ndarray, mu: float
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A closed-form solution of the Navier equations (2.2)-(2.3) for any ``lam``.

    Stream function ``psi = sin^2(pi x) sin^2(pi y)``: ``u = psi_y``, ``v = -psi_x`` vanish on
    the whole boundary of the unit square and ``div (u, v) = 0``, so the body force that makes it
    a solution, ``f = -mu lap(u, v)``, does not depend on ``lam``: the same field solves the
    problem at every Poisson's ratio up to incompressibility -- the standard test of volumetric
    locking.  Returns ``(u, v, f_x, f_y)`` at the points ``(x, y)``.
    """
    pi = np.pi
    u = pi * np.sin(pi * x) ** 2 * np.sin(2 * pi * y)
    v = -pi * np.sin(2 * pi * x) * np.sin(pi * y) ** 2
    fx = -2 * mu * pi**3 * np.sin(2 * pi * y) * (2 * np.cos(2 * pi * x) - 1)
    fy = 2 * mu * pi**3 * np.sin(2 * pi * x) * (2 * np.cos(2 * pi * y) - 1)
    return u, v, fx, fy


def fe_locking_error(n: int, lam: float, mu: float, element: Element) -> float:
    """Relative nodal error ``max |U_h - U| / max |U|`` of the bilinear element on ``n x n``
    squares for :func:`divergence_free_solution` (clamped boundary, consistent body load by
    3x3 Gauss quadrature).  Locking shows as an error that grows with ``lam / mu`` at fixed
    ``n``; a locking-free element keeps an ``O(h^2)`` error independent of ``lam``."""
    n1, h = n + 1, 1.0 / n
    K = fe_stiffness(n, lam, mu, element)
    gx, gw = np.polynomial.legendre.leggauss(3)
    XI, ETA = np.meshgrid(gx, gx)
    W = np.outer(gw, gw).ravel()
    xi, eta = XI.ravel(), ETA.ravel()
    N = 0.25 * np.stack([(1 - xi) * (1 - eta), (1 + xi) * (1 - eta), (1 + xi) * (1 + eta),
                         (1 - xi) * (1 + eta)], axis=1)               # (9, 4)
    ei, ej = np.meshgrid(np.arange(n), np.arange(n))
    xg = (ei.ravel()[:, None] + (xi[None, :] + 1) / 2) * h            # (ne, 9)
    yg = (ej.ravel()[:, None] + (eta[None, :] + 1) / 2) * h
    _, _, fx, fy = divergence_free_solution(xg, yg, mu)
    jac = h * h / 4
    load = np.zeros(2 * n1 * n1)
    dofs = _element_dofs(n)
    np.add.at(load, dofs[:, 0::2], (fx * W) @ N * jac)
    np.add.at(load, dofs[:, 1::2], (fy * W) @ N * jac)
    X, Y = np.meshgrid(np.linspace(0, 1, n1), np.linspace(0, 1, n1))
    ue, ve, _, _ = divergence_free_solution(X.ravel(), Y.ravel(), mu)
    exact = np.empty(2 * n1 * n1)
    exact[0::2], exact[1::2] = ue, ve
    boundary = (X.ravel() == 0) | (X.ravel() == 1) | (Y.ravel() == 0) | (Y.ravel() == 1)
    fixed = np.flatnonzero(np.repeat(boundary, 2))
    free = np.setdiff1d(np.arange(2 * n1 * n1), fixed)
    U = np.zeros_like(exact)
    U[free] = spla.spsolve(K[free][:, free].tocsc(), load[free])
    return float(np.abs(U - exact).max() / np.abs(exact).max())


def incompressible_study(nus: Sequence[float], n: int, mu: float, a: float, b: float,
                         c: float, *, check_n: int) -> dict[str, object]:
    """``cond(A)`` of the bilinear FE block as the shoe becomes incompressible (``nu -> 1/2``),
    fully integrated (locks) beside B-bar (locking free), on ``n x n`` elements at fixed ``mu``;
    with the locking check of :func:`fe_locking_error` on ``check_n x check_n`` elements at
    the same Poisson's ratios.

    Returns ``{"nu", "lam", "n", "cond_q1", "cond_bbar", "A_q1", "A_bbar", "check_n",
    "error_q1", "error_bbar"}`` (lists over ``nus``).
    """
    nus = [float(v) for v in nus]
    lam = lame_from_poisson(np.asarray(nus), mu)
    out: dict[str, list] = {k: [] for k in ("cond_q1", "cond_bbar", "A_q1", "A_bbar",
                                             "error_q1", "error_bbar")}
    for lv in lam:
        for el in ELEMENTS:
            A, cnd = fe_force_response_matrix(n, float(lv), mu, a, b, c, element=el)
            out[f"A_{el}"].append(A)
            out[f"cond_{el}"].append(cnd)
            out[f"error_{el}"].append(fe_locking_error(check_n, float(lv), mu, el))
    return {"nu": nus, "lam": lam.tolist(), "n": int(n), "check_n": int(check_n), **out}


# -- conditioning against the unknown shoe parameters ----------------------------------------
def lame_from_poisson(nu: np.ndarray, mu: float) -> np.ndarray:
    """Plane-strain ``lam = 2 mu nu / (1 - 2 nu)`` for Poisson's ratio ``nu < 1/2``."""
    nu = np.asarray(nu, dtype=float)
    if np.any(nu >= 0.5) or np.any(nu <= -1.0):
        raise ValueError("Poisson's ratio must lie in (-1, 0.5)")
    return 2.0 * mu * nu / (1.0 - 2.0 * nu)


def poisson_sweep(nu: np.ndarray, *, n: int, mu: float, a: float, b: float, c: float
                  ) -> dict[str, np.ndarray]:
    """``cond(A)`` against Poisson's ratio (and ``mu / lam``) at fixed ``mu``.

    ``A`` scales linearly with the modulus at fixed ``nu``, so ``cond(A)`` depends on the
    material only through ``nu`` (equivalently ``mu / lam = (1 - 2 nu) / (2 nu)``).
    """
    nu = np.asarray(nu, dtype=float)
    lam = lame_from_poisson(nu, mu)
    conds = np.array([force_response_matrix(n, float(lv), mu, a, b, c)[1] for lv in lam])
    with np.errstate(divide="ignore"):
        ratio = np.where(lam != 0, mu / lam, np.inf)
    return {"nu": nu, "lam": lam, "mu_over_lam": ratio, "cond": conds}


# -- which reading of the chapter reproduces its A? ------------------------------------------
def chapter_readings(n: int = 50, lam: float = 1.0, mu: float = 0.5, a: float = 0.5,
                     b: float = 0.5, c: float = 0.5) -> list[dict[str, object]]:
    """Evaluate every combination of plausible readings of section 2.4 against the printed A.

    Readings: side condition (standard / literal (2.4)); grid (``n`` intervals / ``n`` nodes);
    Lamé constants as printed, swapped, or turned into plane stress
    (``lam* = 2 lam mu / (lam + 2 mu)``); forces on the top or the bottom edge; sign (stress on
    the block or its reaction); normal derivative one-sided to order 2 or 1; the grid spacing
    divided out or missing; trapezoidal integral or plain sum; rows ``F_y, F_x`` as the text
    defines them or swapped.  Returns one record per reading sorted by the relative Frobenius
    distance ``||A_r - A_chapter|| / ||A_chapter||``.
    """
    out: list[dict[str, object]] = []
    lames = {"printed": (lam, mu), "swapped": (mu, lam),
             "plane_stress": (2 * lam * mu / (lam + 2 * mu), mu)}
    for side, grid, lame in itertools.product(("standard", "literal"), ("intervals", "nodes"),
                                              tuple(lames)):
        nn = n if grid == "intervals" else n - 1
        lm, mm = lames[lame]
        sols = NavierFD(nn, lm, mm, side).solve_cases(a, b, c)  # type: ignore[arg-type]
        for boundary, order, dh, quad in itertools.product(("top", "bottom"), (2, 1),
                                                           (True, False), ("trapezoid", "sum")):
            base = np.column_stack([boundary_forces(s, lm, mm, boundary=boundary,
                                                    one_sided_order=order, divide_by_h=dh,
                                                    quadrature=quad) for s in sols])
            for sign, swap_rows in itertools.product((1.0, -1.0), (False, True)):
                A = sign * (base[[1, 0, 2]] if swap_rows else base)
                dist = float(np.linalg.norm(A - CHAPTER_A) / np.linalg.norm(CHAPTER_A))
                out.append({"side": side, "grid": grid, "lame": lame,
                            "boundary": boundary, "one_sided_order": order,
                            "divide_by_h": dh, "quadrature": quad, "sign": sign,
                            "rows_swapped": swap_rows, "rel_distance": dist,
                            "cond": cond2(A), "A": A})
    out.sort(key=lambda r: r["rel_distance"])  # type: ignore[arg-type,return-value]
    return out


# -- Figure 2.5 and Figure 2.4's fields -------------------------------------------------------
def figure_2_5_paths(A_unit: np.ndarray, q0: np.ndarray, count: int = 41) -> dict[str, object]:
    """Figure 2.5: two families of bottom conditions whose forces barely differ.

    ``A_unit`` is ``A`` per unit amplitude (columns divided by ``q0 = (c, a, b)``).  Along
    ``s in [0, 1]`` one family keeps ``q0``; the other moves by ``s`` times the right singular
    vector of ``A_unit`` with the smallest singular value (sign: largest component positive),
    scaled so the change in the bottom condition is half of ``|q0|`` at ``s = 1``.  Returns the
    two families (``q_base``, ``q_varied`` (count, 3)), their forces (``F_base``, ``F_varied``),
    the relative changes at ``s = 1`` and the direction and singular values.
    """
    _, sv, Vt = np.linalg.svd(A_unit)
    v = Vt[-1] * np.sign(Vt[-1][np.argmax(np.abs(Vt[-1]))])
    s = np.linspace(0.0, 1.0, count)
    step = 0.5 * np.linalg.norm(q0)
    q1 = np.tile(q0, (count, 1))
    q2 = q0 + np.outer(s * step, v)
    F1, F2 = q1 @ A_unit.T, q2 @ A_unit.T
    dq = np.linalg.norm(q2 - q1, axis=1)
    dF = np.linalg.norm(F2 - F1, axis=1)
    return {"s": s, "q_base": q1, "q_varied": q2, "F_base": F1, "F_varied": F2,
            "relative_bc_change": float(dq[-1] / np.linalg.norm(q0)),
            "relative_force_change": float(dF[-1] / np.linalg.norm(F1[-1])),
            "direction_cab": v, "singular_values_unit": sv}


def block_fields(lam: float, mu: float, a: float, b: float, c: float, n: int = 20
                 ) -> dict[str, object]:
    """Coarse displacement fields of the three cases (Figure 2.4), ``u[j][i]``, ``v[j][i]``."""
    sols = NavierFD(n, lam, mu).solve_cases(a, b, c)
    return {"n": n, "cases": list(CASES), "u": [s.u for s in sols], "v": [s.v for s in sols]}


# -- the chapter's study ------------------------------------------------------------------------
def elastic_block_study(*, n: int, lam: float, mu: float, a: float, b: float, c: float,
                        convergence_grids: Sequence[int], fe_grids: Sequence[int],
                        readings_n: int, incompressible_nu: Sequence[float],
                        incompressible_n: int, locking_check_n: int) -> tuple[dict[str, object], dict[str, object]]:
    """Section 2.4 end to end (the keys of the ``footwear.elastic`` config section).

    ``A`` and ``cond(A)`` by finite differences on the chapter's grid (standard and literal
    side condition), the grid study with Richardson extrapolation, bilinear finite elements
    (reactions; reciprocity), every reading of the printed ``A``, Figure 2.5's construction,
    Figure 2.4's fields, the shoe's stiffness ratio for the force-control model (finest FE
    grid) and the incompressible limit (:func:`incompressible_study` on ``incompressible_n``
    elements a side, locking check on ``locking_check_n``).

    Returns ``(doc, timing)``: ``doc`` is deterministic (the same bytes every run);
    ``timing`` holds the wall-clock seconds (grid study per grid, and the total).
    """
    t0 = time.perf_counter()
    A, cond = force_response_matrix(n, lam, mu, a, b, c)
    A_lit, cond_lit = force_response_matrix(n, lam, mu, a, b, c, side="literal")
    conv = grid_convergence(list(convergence_grids), lam, mu, a, b, c)
    fe = {}
    for k in fe_grids:
        Af, cf = fe_force_response_matrix(k, lam, mu, a, b, c)
        K = reciprocity_matrix(Af)
        fe[str(k)] = {"A": Af, "cond": cf, "reciprocity_defect": float(np.abs(K - K.T).max())}
    fine_n = max(fe_grids)
    fe_fine = fe[str(fine_n)]["A"]
    readings = chapter_readings(readings_n, lam, mu, a, b, c)
    by_cond = sorted(readings, key=lambda r: abs(np.log(r["cond"] / CHAPTER_COND)))
    K_rich = reciprocity_matrix(conv.richardson)
    K_fine = reciprocity_matrix(fe_fine)
    amp = np.array([c, a, b])
    doc = {
        "parameters": {"n": n, "lam": lam, "mu": mu, "a": a, "b": b, "c": c,
                       "convergence_grids": list(convergence_grids), "fe_grids": list(fe_grids),
                       "readings_n": readings_n, "incompressible_nu": list(incompressible_nu),
                       "incompressible_n": incompressible_n, "locking_check_n": locking_check_n},
        "rows": list(FORCES), "columns": list(CASES),
        "chapter": {"A": CHAPTER_A, "cond_printed": CHAPTER_COND,
                    "cond_of_printed_A": cond2(CHAPTER_A)},
        "standard": {"n": n, "A": A, "cond": cond},
        "literal_side_condition": {"n": n, "A": A_lit, "cond": cond_lit},
        "grid_convergence": {
            "n": conv.ns, "A": conv.A, "cond": conv.cond,
            "observed_order": conv.order, "richardson_A": conv.richardson,
            "richardson_cond": conv.richardson_cond,
            "finest_grid_error_estimate": conv.error_estimate,
            "observed_order_spread": conv.order_spread,
        },
        "finite_elements": fe,
        "chapter_vs_richardson": {
            "ratio": CHAPTER_A / np.where(np.abs(conv.richardson) > 1e-9, conv.richardson,
                                          np.nan),
            "rel_distance": float(np.linalg.norm(conv.richardson - CHAPTER_A)
                                  / np.linalg.norm(CHAPTER_A)),
            "rel_distance_best_sign": float(min(
                np.linalg.norm(sg * conv.richardson - CHAPTER_A) for sg in (1, -1))
                / np.linalg.norm(CHAPTER_A)),
        },
        "fd_richardson_vs_fe_max_rel_diff": float(
            np.max(np.abs(conv.richardson - fe_fine)[np.abs(fe_fine) > 0.05]
                   / np.abs(fe_fine)[np.abs(fe_fine) > 0.05])),
        "checks": {
            "mirror_F_x_compression": float(A[1, 1]),
            "mirror_F_y_shear": float(A[0, 0]),
            "mirror_M_minus_half_F_y_compression": float(A[2, 1] - A[0, 1] / 2),
            "reciprocity_defect_fd_n": float(np.abs(reciprocity_matrix(A)
                                                    - reciprocity_matrix(A).T).max()),
            "reciprocity_defect_fd_richardson": float(np.abs(K_rich - K_rich.T).max()),
            "shear_force_over_mu_c": float(-conv.richardson[1, 0] / (mu * c)),
            "compression_force_bounds": [4 * mu * (lam + mu) / (lam + 2 * mu) * a,
                                         (lam + 2 * mu) * a],
            "compression_force": float(-conv.richardson[0, 1]),
            "chapter_compression_force": float(CHAPTER_A[0, 1]),
        },
        # k_t / k_n of the force-control sole: shear over compression stiffness of the block
        # (finest FE grid), read by the force-control step
        "shear_to_compression_stiffness": float(K_fine[0, 0] / K_fine[1, 1] * (a / c)),
        "shear_to_compression_stiffness_grid": fine_n,
        "readings": {
            "count": len(readings),
            "closest_A": readings[:8],
            "closest_cond": by_cond[:5],
        },
        "figure_2_5": figure_2_5_paths(conv.richardson / amp[None, :], amp),
        "figure_2_4_fields": block_fields(lam, mu, a, b, c),
        "incompressible": incompressible_study(incompressible_nu, incompressible_n, mu, a, b,
                                               c, check_n=locking_check_n),
    }
    timing = {"grid_convergence": {"n": conv.ns, "seconds": conv.seconds},
              "seconds_total": time.perf_counter() - t0}
    return doc, timing
