"""The fractal undulation of the synthetic terrain (terrain/synthetic.py), made in bands of rows.

One 16384² surface is three seconds-long numpy calls (the noise, two FFTs) and a filter over 10⁸
frequencies: a job running it could not be cancelled for a minute. The same arithmetic runs here in
bands, calling ``step(fraction)`` between them (where a cancel lands), and gives the very same bits:
the noise is drawn row band by row band from the same stream; the 2-D FFTs are the 1-D transforms
that pocketfft's own ``rfft2``/``irfft2`` are made of (rows, then columns; columns, then rows), with
the orthonormal factor applied where pocketfft applies it; the filter's variance is summed over the
whole array at once, as before (a sum in bands would round differently).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.fft as sfft

# Mars topography is self-affine at metre-hectometre baselines with Hurst exponent H ~ 0.7-0.8
# (Orosei et al. 2003, JGR 108); a 2-D power spectrum P(k) ~ k^-(2+2H) gives BETA = -3.6 for H = 0.8
# (the 1-D profile exponent is -2.6). With H = 0.5 (BETA = -3) the cell-scale slopes come out at
# 20-30 deg for any sensible relief, unlike landing sites.
BETA = -3.6
HURST = -(BETA + 2.0) / 2.0
RMS_100M = 0.6  # m, expected RMS relief of a 100 m patch (0.4-0.8 m realised)
LAMBDA_C = 2.0  # m; below this, roughness is carried by the explicit rocks
BAND_CELLS = 1 << 22  # cells of one band: ~0.1-0.3 s of each stage here
# Stage weights of the whole (about their share of the time).
_NOISE, _FORWARD, _FILTER, _INVERSE = 0.2, 0.2, 0.25, 0.35


def fractal(rng, n: int, cell: float, step=None) -> np.ndarray:
    """An ``n`` x ``n`` float32 self-affine surface on cells of ``cell`` metres from ``rng``.

    White noise filtered in the frequency domain rather than drawn spectral coefficients, so the
    expected variance is exactly mean(|filter|^2) (orthonormal FFT); the *expected* RMS is normalised
    (self-affine: it grows as L^H), not the realised one, so cell-scale slopes do not depend on the seed
    or the patch size. ``step(fraction)`` is called between bands, fraction in [0, 1].

    Examples
    --------
    >>> z = fractal(np.random.default_rng(1), 64, 0.5)
    >>> z.shape, z.dtype.name
    ((64, 64), 'float32')
    """
    step = step or (lambda fraction: None)
    rows = max(8, (BAND_CELLS // n) // 8 * 8)  # whole groups of 8 lines, as pocketfft batches them
    bands = [(r, min(r + rows, n)) for r in range(0, n, rows)]
    half = n // 2 + 1
    noise = np.empty((n, n))
    for k, (r0, r1) in enumerate(bands):
        noise[r0:r1] = rng.standard_normal((r1 - r0, n))
        step(_NOISE * (k + 1) / len(bands))
    # rfft2(noise, norm="ortho"): the rows' real transforms scaled by 1/n, then the columns' (unscaled).
    spec = np.empty((n, half), dtype=np.complex128)
    for k, (r0, r1) in enumerate(bands):
        spec[r0:r1] = sfft.rfft(noise[r0:r1], axis=1, norm="forward", workers=1)
        step(_NOISE + _FORWARD * 0.5 * (k + 1) / len(bands))
    del noise
    col_bands = [(c, min(c + rows, half)) for c in range(0, half, rows)]
    for k, (c0, c1) in enumerate(col_bands):
        spec[:, c0:c1] = sfft.fft(spec[:, c0:c1], axis=0, norm="backward", workers=1)
        step(_NOISE + _FORWARD * (0.5 + 0.5 * (k + 1) / len(col_bands)))
    kx = np.fft.fftfreq(n, d=cell)[:, None]
    ky = np.fft.rfftfreq(n, d=cell)[None, :]
    filt = np.empty((n, half))
    for k, (r0, r1) in enumerate(bands):
        kk = np.hypot(kx[r0:r1], ky)
        if r0 == 0:
            kk[0, 0] = np.inf  # no mean
        filt[r0:r1] = kk ** (BETA / 2.0) * np.exp(-0.5 * (kk * LAMBDA_C) ** 2)
        step(_NOISE + _FORWARD + _FILTER * 0.8 * (k + 1) / len(bands))
    weight = np.full(ky.shape, 2.0)  # the rfft half-plane stands for both halves
    weight[0, 0] = 1.0
    if n % 2 == 0:
        weight[0, -1] = 1.0
    expected_var = float((filt**2 * weight).sum()) / n**2
    target = RMS_100M * (n * cell / 100.0) ** HURST
    scale = target / math.sqrt(expected_var)
    for r0, r1 in bands:
        spec[r0:r1] *= filt[r0:r1] * scale
    del filt
    step(_NOISE + _FORWARD + _FILTER)
    # irfft2(spec, s=(n, n), norm="ortho"): the columns' inverse transforms (unscaled), then the rows'
    # real ones scaled by 1/n.
    for k, (c0, c1) in enumerate(col_bands):
        spec[:, c0:c1] = sfft.ifft(spec[:, c0:c1], axis=0, norm="forward", workers=1)
        step(_NOISE + _FORWARD + _FILTER + _INVERSE * 0.5 * (k + 1) / len(col_bands))
    z = np.empty((n, n), dtype=np.float32)
    for k, (r0, r1) in enumerate(bands):
        z[r0:r1] = sfft.irfft(spec[r0:r1], n=n, axis=1, norm="backward", workers=1)
        step(_NOISE + _FORWARD + _FILTER + _INVERSE * (0.5 + 0.5 * (k + 1) / len(bands)))
    return z
