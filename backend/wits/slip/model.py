"""A slope-dependent slip model: longitudinal slip as a function of the slope along the heading.

MER operations predicted a drive's shortfall from the slope it climbs: slip fitted from visual
odometry against the slope along the heading, small on the flat and rising faster than linearly
uphill (Helmick et al. 2006, "Slip-compensated path following for planetary exploration rovers";
Angelova et al. 2007, "Learning and prediction of slip from visual information", J. Field Robotics
24(3)). wits fits the same shape by least squares, linear in its parameters:

    slip(θ) = a + b·θ⁺ + c·θ⁺² + d·θ⁻ + e·θ⁻²      θ⁺ = max(θ, 0), θ⁻ = min(θ, 0), θ in degrees (+ uphill)

so that downhill (d, e; slip < 0 where the rover skids further than its wheels turn, > 0 where it
still falls short of its horizontal leg, as a rover counting wheel turns does on any slope) is fitted
apart from uphill. The result is clipped to [−0.5, 0.95]: a wheel never travels twice its turn, and a model never
predicts a rover that stops for good.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError

SLIP_MIN, SLIP_MAX = -0.5, 0.95
LINEAR_SPREAD_DEG, CURVE_SPREAD_DEG = 3.0, 10.0  # slopes a side's measurements must span for its terms


@dataclass(frozen=True)
class SlipModel:
    """Fitted slip against slope (module docstring).

    Attributes
    ----------
    a, b, c, d, e : float
        The coefficients: flat-ground slip, uphill linear (1/deg) and quadratic (1/deg²), downhill
        linear (1/deg) and quadratic (1/deg²).
    sigma : float
        The standard deviation of the measured slip about the model (the fit's residual spread).
    samples : int
        How many measurements it was fitted on (0: the model of no slip).
    slope_min_deg, slope_max_deg : float
        The slopes it saw; beyond them it extrapolates (the web app says so).
    """

    a: float = 0.0
    b: float = 0.0
    c: float = 0.0
    d: float = 0.0
    e: float = 0.0
    sigma: float = 0.0
    samples: int = 0
    slope_min_deg: float = 0.0
    slope_max_deg: float = 0.0

    def slip(self, slope_deg):
        """Predicted longitudinal slip at slopes along the heading (degrees, + uphill). A fitted model
        holds its value at the edge of the slopes it saw rather than extrapolate its curve beyond them.

        Examples
        --------
        >>> SlipModel(a=0.01, b=0.004, c=0.0005, d=0.002).slip(np.array([-10.0, 0.0, 10.0])).round(3).tolist()
        [-0.01, 0.01, 0.1]
        """
        t = np.asarray(slope_deg, dtype=float)
        if self.samples:
            t = np.clip(t, self.slope_min_deg, self.slope_max_deg)
        up, down = np.maximum(t, 0.0), np.minimum(t, 0.0)
        return np.clip(self.a + self.b * up + self.c * up * up + self.d * down + self.e * down * down,
                       SLIP_MIN, SLIP_MAX)

    def as_dict(self) -> dict:
        return asdict(self)


NO_SLIP = SlipModel()


def fit_slip(slope_deg, slip, min_samples: int = 20) -> SlipModel:
    """Fit :class:`SlipModel` to measured slips.

    Parameters
    ----------
    slope_deg, slip : array_like, shape (n,)
        Slope along the heading (degrees, + uphill) and the longitudinal slip measured there
        (:func:`wits.slip.measured_slip`). Non-finite pairs are dropped.
    min_samples : int
        Fewer finite pairs than this is an :class:`~wits.errors.InputError`: a fit on a handful of
        points would predict more than it knows.

    Returns
    -------
    SlipModel
        A side (uphill, downhill) with no measurements keeps a coefficient of 0 there.

    Examples
    --------
    >>> theta = np.linspace(-15, 25, 200)
    >>> truth = SlipModel(a=0.02, b=0.003, c=0.0006, d=0.004, e=0.0002)
    >>> fitted = fit_slip(theta, truth.slip(theta))
    >>> [round(v, 4) for v in (fitted.a, fitted.b, fitted.c, fitted.d, fitted.e)]
    [0.02, 0.003, 0.0006, 0.004, 0.0002]
    """
    t, s = (np.asarray(v, dtype=float).ravel() for v in (slope_deg, slip))
    if t.shape != s.shape:
        raise InputError("slope_deg and slip must be of one length", field="slip")
    keep = np.isfinite(t) & np.isfinite(s)
    t, s = t[keep], s[keep]
    if len(t) < min_samples:
        raise InputError(f"a slip model needs at least {min_samples} measurements of slip while driving, "
                         f"got {len(t)}", field="drives")
    up, down = np.maximum(t, 0.0), np.minimum(t, 0.0)
    columns = {"a": np.ones_like(t)}
    # A side's slope term needs measurements spread over its slopes, its curvature more of them: a
    # short drive on one slope says what slip is there, not how it changes (its line would be noise).
    for side, names in ((up, ("b", "c")), (-down, ("d", "e"))):
        seen = side[side > 0.5]
        spread = float(np.ptp(seen)) if len(seen) >= min_samples else 0.0
        sign = 1.0 if names[0] == "b" else -1.0
        if spread >= LINEAR_SPREAD_DEG:
            columns[names[0]] = sign * side
        if spread >= CURVE_SPREAD_DEG:
            columns[names[1]] = side * side
    design = np.column_stack(list(columns.values()))
    coef, *_ = np.linalg.lstsq(design, s, rcond=None)
    fitted = dict(zip(columns, (float(v) for v in coef)))
    resid = s - design @ coef
    dof = max(len(s) - len(coef), 1)
    return SlipModel(**fitted, sigma=float(np.sqrt(np.sum(resid * resid) / dof)), samples=int(len(s)),
                     slope_min_deg=float(t.min()), slope_max_deg=float(t.max()))


def binned(slope_deg, slip, width_deg: float = 2.0) -> dict:
    """Measured slip in bins of slope, for the plot beside the fitted curve: bin centres, mean, standard
    deviation and count (bins with no measurement left out).

    Examples
    --------
    >>> binned([0.5, 1.5, 2.5], [0.1, 0.3, 0.5])["mean"]
    [0.2, 0.5]
    """
    t, s = (np.asarray(v, dtype=float).ravel() for v in (slope_deg, slip))
    keep = np.isfinite(t) & np.isfinite(s)
    t, s = t[keep], s[keep]
    if len(t) == 0:
        return {"slope_deg": [], "mean": [], "std": [], "count": []}
    index = np.floor(t / width_deg).astype(int)
    out = {"slope_deg": [], "mean": [], "std": [], "count": []}
    for i in np.unique(index):
        v = s[index == i]
        out["slope_deg"].append(float((i + 0.5) * width_deg))
        out["mean"].append(round(float(v.mean()), 12))
        out["std"].append(float(v.std()))
        out["count"].append(int(len(v)))
    return out
