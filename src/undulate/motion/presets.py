"""Swimming-mode presets: backbone waves written in body lengths (METHODS §2.3, (M15), (M1)).

Every preset is a travelling wave of the backbone written relative to the body,

    H(s, t) / L = A(s) · sin(k s − 2π t),      A(s) = Σ_j a_j s^j,   k = 2π L / λ,

with ``s`` a dimensionless position along the body and ``A`` the amplitude
envelope (half the peak-to-peak excursion, in units of the length ``L``).  Two
kinds of reference exist in the literature:

- ``"fix"``: ``s = X / L`` is measured from the fix point and ``A(0) = 0``, so
  ``H`` already vanishes at the fix point.  The paper's trout (M1) is written so:
  ``f = (a X² + b X) sin(c X − 2π t)`` is ``L · A(X/L) sin(cL · X/L − 2π t)``
  with ``a_1 = b``, ``a_2 = a L`` and ``k = c L``.
- ``"nose"``: ``s = ξ = x / L`` is measured from the nose tip, as in most
  published midline kinematics.  The envelope does not vanish anywhere, so the
  wave is taken relative to the fix point ``ξ_f`` (METHODS §2 requires
  ``f(0, t) = 0``):

      f / L = H(ξ_f + X/L, t) − H(ξ_f, t).

  Subtracting ``H(ξ_f, t)`` moves the whole backbone by the same lateral
  distance: the curve, its arc length and every shape of the body are those of
  the published wave; only the frame follows the fix point sideways.

A wave in body lengths scales with the body: the same preset gives the same
number of wavelengths along a 0.1 m minnow and a 7 m orca, which a wave with
coefficients in 1/m does not.

Frequency for a swimming speed.  Each preset carries the published relation of
its tail-beat frequency to the length-specific speed ``U/L``: a linear law
``f = p U/L + q`` (trout: Bainbridge 1958; eel model: Carling et al. 1998;
cetaceans: Rohr & Fish 2004), or, where only a Strouhal number is reported for
the mode, ``f = St · U / (2 A(tail) L)``.

This module takes and returns plain numbers and arrays; the text of
:func:`wave_expression` is what :class:`undulate.motion.Wave` parses.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from undulate.errors import ConfigError
from undulate.vocabulary import PRESET_BEND_PLANE

#: Time samples per cycle used by :func:`wave_figures` (harmonic analysis of the wave).
_CYCLE_SAMPLES = 256
#: Time samples of the tail tip's excursion in :func:`wave_figures` (before refinement).
_TAIL_SAMPLES = 1024


@dataclass(frozen=True)
class FrequencyLaw:
    """Tail-beat frequency as a function of swimming speed and body length.

    Attributes
    ----------
    kind : {"linear", "strouhal"}
        ``"linear"``: ``f = slope · U/L + intercept`` (Hz, ``U/L`` in 1/s).
        ``"strouhal"``: ``f = strouhal · U / (2 A_tail L)`` with ``A_tail`` the
        preset's tail half-amplitude in units of ``L``.
    slope : float
        Dimensionless slope of the linear law (body lengths per beat, inverted).
    intercept : float
        Hz, linear law only.
    strouhal : float
        Strouhal number of the ``"strouhal"`` law.
    source : str
        Where the law comes from.
    """

    kind: str
    slope: float = 0.0
    intercept: float = 0.0
    strouhal: float = 0.0
    source: str = ""


@dataclass(frozen=True)
class Preset:
    """A swimming-mode preset: a backbone wave in body lengths and its published figures.

    Attributes
    ----------
    name : str
        Preset name (``[motion] preset``).
    mode : str
        Swimming mode it stands for.
    envelope : tuple of float
        Ascending polynomial coefficients ``a_j`` of ``A(s)`` (units of ``L``).
    wavenumber : float
        ``k = 2π L / λ`` (radians per body length).
    reference : {"fix", "nose"}
        Where ``s = 0`` is, see the module notes.
    fix_fraction : float or None
        ``x_f / L`` the wave was written for (trout: 0.083 m of 0.40 m); None
        when the body's own fix point is used.
    frequency : FrequencyLaw
        Tail-beat frequency for a swimming speed.
    source : str
        Publications of the envelope and the wavelength, and what was chosen here.
    """

    name: str
    mode: str
    envelope: tuple
    wavenumber: float
    reference: str
    fix_fraction: float | None
    frequency: FrequencyLaw
    source: str

    @property
    def bend(self) -> str:
        """Default bend plane (:data:`undulate.vocabulary.PRESET_BEND_PLANE`)."""
        return PRESET_BEND_PLANE[self.name]

    @property
    def wavelength(self) -> float:
        """Wavelength ``λ / L`` of the travelling wave (body lengths)."""
        return 2.0 * math.pi / self.wavenumber


#: Length of the paper's trout and its fix point behind the nose (METHODS §2, (M1)), m.
TROUT_LENGTH = 0.40
TROUT_FIX_POINT = 0.083

_BAINBRIDGE = FrequencyLaw(
    kind="linear", slope=4.0 / 3.0, intercept=4.0 / 3.0,
    source="Bainbridge (1958) J. Exp. Biol. 35:109, dace, trout and goldfish above 5 beats/s: "
           "U = L (3 f - 4)/4 (cm, Hz), i.e. f = (4/3) U/L + 4/3 Hz",
)

PRESETS: dict[str, Preset] = {
    "trout": Preset(
        name="trout", mode="subcarangiform (rainbow trout, the paper's default)",
        # (M1) with a = 0.023 1/m, b = 0.2573, c = 15 1/m at L = 0.40 m:
        # a_1 = b, a_2 = a L = 0.0092, k = c L = 6.
        envelope=(0.0, 0.2573, 0.0092), wavenumber=6.0, reference="fix",
        fix_fraction=TROUT_FIX_POINT / TROUT_LENGTH, frequency=_BAINBRIDGE,
        source="METHODS (M1) / the paper's (P17), rainbow-trout cruising kinematics for a "
               "0.40 m trout with the fix point 0.083 m behind the nose; written here in body "
               "lengths (a L, b, c L).  Tail half-amplitude 0.21 L, wavelength 1.05 L.",
    ),
    "anguilliform": Preset(
        name="anguilliform", mode="anguilliform (eel)",
        # 0.125 (ξ + 0.03125) / 1.03125: tail half-amplitude 0.125 L, nose 0.0038 L.
        envelope=(0.125 * 0.03125 / 1.03125, 0.125 / 1.03125), wavenumber=2.0 * math.pi,
        reference="nose", fix_fraction=None,
        frequency=FrequencyLaw(
            kind="linear", slope=1.0 / 0.77, intercept=0.0,
            source="Carling, Williams & Bowtell (1998) J. Exp. Biol. 201:3143: the "
                   "self-propelled model swims at 0.77 times the wave speed λ f with λ = L, "
                   "so f = U / (0.77 L)",
        ),
        source="Carling, Williams & Bowtell (1998) J. Exp. Biol. 201:3143 (also Kern & "
               "Koumoutsakos 2006 J. Exp. Biol. 209:4841): linear envelope "
               "0.125 (ξ + 0.03125)/1.03125 L, one wavelength per body length.",
    ),
    "carangiform": Preset(
        name="carangiform", mode="carangiform (mackerel)",
        envelope=(0.02, -0.08, 0.16), wavenumber=2.0 * math.pi / 0.95, reference="nose",
        fix_fraction=None,
        frequency=FrequencyLaw(
            kind="strouhal", strouhal=0.25,
            source="Borazjani & Sotiropoulos (2008) J. Exp. Biol. 211:1541: carangiform "
                   "swimmers in nature swim near St = 0.25",
        ),
        source="Borazjani & Sotiropoulos (2008) J. Exp. Biol. 211:1541, the quadratic fit to "
               "the mackerel kinematics of Videler & Hess (1984) J. Exp. Biol. 109:209: "
               "A = 0.02 - 0.08 ξ + 0.16 ξ² (tail 0.1 L), wavelength 0.95 L.",
    ),
    "thunniform": Preset(
        name="thunniform", mode="thunniform (tuna)",
        envelope=(0.01, 0.0, 0.0, 0.0, 0.09), wavenumber=2.0 * math.pi / 1.2, reference="nose",
        fix_fraction=None,
        frequency=FrequencyLaw(
            kind="strouhal", strouhal=0.30,
            source="the 0.25-0.35 Strouhal range of greatest propulsive efficiency "
                   "(Triantafyllou et al. 1993, as compiled by Rohr & Fish 2004 J. Exp. Biol. "
                   "207:1633), its centre",
        ),
        source="Modelled, no fitted envelope found: the thunniform trait (the anterior body "
               "held stiff, the excursion confined to the posterior third; Lindsey 1978, "
               "Donley & Dickson 2000 J. Exp. Biol. 203:3103) as A = 0.01 + 0.09 ξ⁴; tail "
               "half-amplitude 0.1 L (the largest tail excursion, about L/5 peak to peak, of "
               "Bainbridge 1958); wavelength 1.2 L, as measured for scombrids in the tuna "
               "water tunnel (Sepulveda, Dickson & Graham 2003 J. Exp. Biol. 206:2749).",
    ),
    "cetacean": Preset(
        name="cetacean", mode="cetacean (dolphin), dorsoventral",
        envelope=(0.02, -0.12, 0.20), wavenumber=2.0 * math.pi / 1.0, reference="nose",
        fix_fraction=None,
        frequency=FrequencyLaw(
            kind="linear", slope=0.89, intercept=0.59,
            source="Rohr & Fish (2004) J. Exp. Biol. 207:1633, Fig. 2: all odontocete data, "
                   "f = 0.89 U/L + 0.59 Hz (r² = 0.8, N = 267)",
        ),
        source="Fluke peak-to-peak excursion about 0.2 L at all cruising speeds (Fish 1998 "
               "J. Exp. Biol. 201:2867; Rohr & Fish 2004 Fig. 1), so a tail half-amplitude "
               "of 0.1 L; the envelope A = 0.02 - 0.12 ξ + 0.2 ξ² (least motion, 0.002 L, at "
               "ξ = 0.3, the anterior body nearly rigid) and the wavelength 1.0 L are "
               "modelled, not fitted to a published midline.",
    ),
}

#: Preset used when none is named.
DEFAULT_PRESET = "trout"


def preset_names() -> tuple[str, ...]:
    """Names of the built-in presets, default first."""
    return (DEFAULT_PRESET,) + tuple(n for n in PRESETS if n != DEFAULT_PRESET)


def get_preset(name: str) -> Preset:
    """Return the preset called ``name``.

    Parameters
    ----------
    name : str
        One of :func:`preset_names`.

    Returns
    -------
    Preset

    Raises
    ------
    ConfigError
        Unknown name (the message lists the known ones).
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(
            f"motion.preset = {name!r}: unknown preset; choose one of {', '.join(preset_names())}"
        )
    return PRESETS[name]


def _fraction(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ConfigError(f"{what} = {value!r}: expected a finite number")
    return float(value)


def fix_fraction_of(preset: Preset, fix_fraction: float | None = None) -> float:
    """The fix point ``x_f / L`` a preset is evaluated with.

    Parameters
    ----------
    preset : Preset
        The preset.
    fix_fraction : float, optional
        The body's fix point as a fraction of its length behind the nose; used
        by ``"nose"`` presets.  A ``"fix"`` preset is written from its own fix
        point and ignores it for the wave (the fraction still fixes where the
        tail is, :func:`tail_position`).

    Returns
    -------
    float
        ``x_f / L`` in ``[0, 1)``.
    """
    if fix_fraction is None:
        fix_fraction = preset.fix_fraction if preset.fix_fraction is not None else 0.2
    xf = _fraction(fix_fraction, "fix point fraction x_f/L")
    if not 0.0 <= xf < 1.0:
        raise ConfigError(f"fix point fraction x_f/L = {xf!r}: must lie in [0, 1)")
    return xf


def tail_position(preset: Preset, fix_fraction: float | None = None) -> float:
    """``X / L`` of the tail tip measured from the fix point, ``1 − x_f/L``."""
    return 1.0 - fix_fraction_of(preset, fix_fraction)


def envelope(preset: Preset, s) -> np.ndarray:
    """Amplitude envelope ``A(s)`` (half peak-to-peak, units of ``L``) at positions ``s``."""
    return np.polynomial.polynomial.polyval(np.asarray(s, dtype=np.float64),
                                            np.asarray(preset.envelope))


def travelling_wave(preset: Preset, s, t) -> np.ndarray:
    """``H(s, t)/L = A(s) sin(k s − 2π t)`` in the preset's own reference (broadcast)."""
    s = np.asarray(s, dtype=np.float64)
    return envelope(preset, s) * np.sin(preset.wavenumber * s - 2.0 * np.pi * np.asarray(t))


def body_wave(preset: Preset, u, t, *, fix_fraction: float | None = None) -> np.ndarray:
    """Backbone excursion ``f/L`` at ``u = X/L`` from the fix point and cycle time ``t``.

    Parameters
    ----------
    preset : Preset
        The preset.
    u : array_like
        Axial positions from the fix point in body lengths (``u < 0``: head).
    t : array_like
        Cycle time (broadcast against ``u``).
    fix_fraction : float, optional
        The body's ``x_f / L`` (``"nose"`` presets; default 0.2, METHODS §7).

    Returns
    -------
    ndarray
        ``f / L``, zero at ``u = 0`` for every ``t``.

    Notes
    -----
    ``"fix"``: ``H(u, t)``.  ``"nose"``: ``H(ξ_f + u, t) − H(ξ_f, t)`` (module notes).
    This is the numpy twin of :func:`wave_expression`.
    """
    u = np.asarray(u, dtype=np.float64)
    if preset.reference == "fix":
        return travelling_wave(preset, u, t)
    xf = fix_fraction_of(preset, fix_fraction)
    return travelling_wave(preset, xf + u, t) - travelling_wave(preset, xf, t)


def _poly_text(coeffs) -> tuple[str, dict]:
    """``b0 + b1*X + …`` with one named parameter per non-zero coefficient."""
    terms, params = [], {}
    for j, c in enumerate(coeffs):
        if c == 0.0:
            continue
        name = f"b{j}"
        params[name] = float(c)
        terms.append(name if j == 0 else f"{name}*X" if j == 1 else f"{name}*X**{j}")
    return (" + ".join(terms) if terms else "0"), params


def metre_coefficients(preset: Preset, length: float, *, fix_fraction: float | None = None
                       ) -> tuple[np.ndarray, float, float, float]:
    """The preset in metres: ``f = B(X) sin(κ X + φ − 2π t) − C sin(φ − 2π t)``.

    Parameters
    ----------
    preset : Preset
        The preset.
    length : float
        Body length ``L`` (m).
    fix_fraction : float, optional
        The body's ``x_f / L`` (``"nose"`` presets).

    Returns
    -------
    B : ndarray
        Ascending coefficients of ``B(X) = L A(s_f + X/L)`` in metres per metre^j.
    kappa : float
        ``κ = k / L`` (1/m).
    phi : float
        ``φ = k s_f`` (rad), 0 for ``"fix"`` presets.
    C : float
        ``L A(s_f)`` (m), 0 for ``"fix"`` presets (``s_f`` = ``x_f/L`` for ``"nose"``).

    Notes
    -----
    Computed in float64 directly from the body-relative coefficients, so that the
    trout at ``L = 0.40 m`` gives exactly (M1): ``0.0092 / 0.4 = 0.023`` and
    ``6 / 0.4 = 15`` in floating point.
    """
    L = _fraction(length, "body length L (m)")
    if not L > 0:
        raise ConfigError(f"body length L = {L!r} m: must be positive")
    a = np.asarray(preset.envelope, dtype=np.float64)
    if preset.reference == "fix":
        B = np.array([a[j] * L if j == 0 else a[j] / L ** (j - 1) for j in range(a.size)])
        return B, preset.wavenumber / L, 0.0, 0.0
    sf = fix_fraction_of(preset, fix_fraction)
    # A(sf + X/L) = Σ_j a_j (sf + X/L)^j, expanded in powers of X.
    poly = np.zeros(a.size)
    for j, aj in enumerate(a):
        term = np.polynomial.polynomial.polypow([sf, 1.0 / L], j)
        poly[: term.size] += aj * term
    B = L * poly
    C = L * float(np.polynomial.polynomial.polyval(sf, a))
    B[0] = C  # the same number, so that f(0, t) = 0 holds exactly
    return B, preset.wavenumber / L, preset.wavenumber * sf, C


def wave_expression(preset: Preset, length: float, *, fix_fraction: float | None = None,
                    ) -> tuple[str, dict]:
    """The preset as a motion expression in metres, ``f(X, t) = L · (f/L)(X/L, t)``.

    Parameters
    ----------
    preset : Preset
        The preset.
    length : float
        Body length ``L`` (m).
    fix_fraction : float, optional
        The body's ``x_f / L`` (``"nose"`` presets).

    Returns
    -------
    text : str
        Expression in ``X`` (m from the fix point) and ``t`` with named parameters.
    parameters : dict of str to float
        The coefficients of :func:`metre_coefficients`: ``b0, b1, …`` (m^(1−j)),
        ``kappa`` (1/m) and, for ``"nose"`` presets, ``phi`` (rad) (``b0`` is ``C``).

    Notes
    -----
    For the trout at ``L = 0.40 m`` this is (M1) with ``a = 0.023``,
    ``b = 0.2573``, ``c = 15`` bit for bit.
    """
    B, kappa, phi, C = metre_coefficients(preset, length, fix_fraction=fix_fraction)
    env, params = _poly_text(B)
    params["kappa"] = float(kappa)
    if preset.reference == "fix":
        return f"({env})*sin(kappa*X - 2*pi*t)", params
    params["phi"] = float(phi)
    return f"({env})*sin(kappa*X + phi - 2*pi*t) - b0*sin(phi - 2*pi*t)", params


# ----------------------------------------------------------------------- figures
@dataclass(frozen=True)
class WaveFigures:
    """Tail-beat amplitude and wavelength of a backbone wave, in body lengths.

    Attributes
    ----------
    tail_amplitude : float
        Half the peak-to-peak excursion of the tail tip over a cycle, ``A/L``.
    wavelength : float
        ``λ / L`` from the phase slope of the first time harmonic over the
        posterior half of the body (``inf`` for a standing wave).
    """

    tail_amplitude: float
    wavelength: float


def _extreme(wave, u: float, sign: float) -> float:
    """Largest (``sign = 1``) or smallest (``-1``) value of ``wave(u, t)`` over a cycle.

    Sampled on :data:`_TAIL_SAMPLES` times, then refined at the vertex of the parabola
    through the best sample and its two neighbours.
    """
    n = _TAIL_SAMPLES
    t = np.arange(n) / n

    def at(times):
        v = np.asarray(wave(np.array([[u]]), np.asarray(times)[None, :]), dtype=np.float64)
        return sign * np.broadcast_to(v.reshape(-1), (np.size(times),))

    v = at(t)
    i = int(np.argmax(v))
    a, b, c = v[(i - 1) % n], v[i], v[(i + 1) % n]
    den = a - 2.0 * b + c
    shift = 0.0 if den >= 0 else 0.5 * (a - c) / den
    refined = float(at(np.array([(t[i] + shift / n) % 1.0]))[0])
    return sign * max(refined, float(b))


def wave_figures(wave, u_tail: float, *, u_from: float | None = None) -> WaveFigures:
    """Measure the tail amplitude and the wavelength of any wave ``f/L(u, t)``.

    Parameters
    ----------
    wave : callable
        ``(u, t) -> f/L`` vectorised, ``u = X/L`` from the fix point, ``t`` the
        cycle time; broadcast over arrays of shape ``(n, 1)`` and ``(1, m)``.
    u_tail : float
        ``X/L`` of the tail tip.
    u_from : float, optional
        Start of the range over which the wavelength is measured (default: the
        posterior half, ``u_tail − 0.5``).

    Returns
    -------
    WaveFigures

    Notes
    -----
    The first time harmonic ``c_1(u) = Σ_m f(u, t_m) e^{2πi t_m}`` of a wave
    ``A(u) sin(k u − 2π t)`` has the phase ``k u`` (up to a constant), so
    ``k`` is the least-squares slope of the unwrapped phase over the range and
    ``λ = 2π / k``.  The amplitude is ``(max_t f − min_t f)/2`` at the tail tip
    on :data:`_CYCLE_SAMPLES` times.  Works for any user expression; for the
    presets' pure travelling waves it returns ``A(tail)`` and ``2π/k``.
    """
    t = (np.arange(_CYCLE_SAMPLES) / _CYCLE_SAMPLES)[None, :]
    u0 = float(u_tail) - 0.5 if u_from is None else float(u_from)
    u = np.linspace(u0, float(u_tail), 401)[:, None]
    F = np.asarray(wave(u, t), dtype=np.float64)
    F = np.broadcast_to(F, (u.shape[0], t.shape[1]))
    amplitude = 0.5 * (_extreme(wave, float(u_tail), 1.0) - _extreme(wave, float(u_tail), -1.0))
    c1 = F @ np.exp(2j * np.pi * t[0])
    strong = np.abs(c1) > 1e-9 * max(float(np.abs(c1).max()), 1e-300)
    if strong.sum() < 2:
        return WaveFigures(tail_amplitude=amplitude, wavelength=math.inf)
    phase = np.unwrap(np.angle(c1[strong]))
    slope = float(np.polyfit(u[strong, 0], phase, 1)[0])
    wavelength = math.inf if abs(slope) < 1e-9 else 2.0 * math.pi / abs(slope)
    return WaveFigures(tail_amplitude=amplitude, wavelength=wavelength)


def tail_amplitude(preset: Preset) -> float:
    """Published tail half-amplitude ``A(s_tail)/L`` of a preset (its own reference frame).

    Notes
    -----
    ``"nose"`` presets: ``A(1)``.  ``"fix"`` presets: ``A(1 − x_f/L)`` with the
    preset's own fix point.  The excursion seen in the frame that follows the
    fix point (what the frames contain) is measured by :func:`wave_figures`.
    """
    s_tail = 1.0 if preset.reference == "nose" else tail_position(preset)
    return float(envelope(preset, s_tail))


def tail_beat_frequency(preset: Preset, speed: float, length: float) -> float:
    """Tail-beat frequency (Hz) at swimming speed ``speed`` (m/s) of a body of ``length`` (m).

    Parameters
    ----------
    preset : Preset
        The preset (its :class:`FrequencyLaw`).
    speed : float
        Swimming speed ``U`` (m/s), positive.
    length : float
        Body length ``L`` (m), positive.

    Returns
    -------
    float
        ``f`` in Hz.

    Raises
    ------
    ConfigError
        Non-positive speed or length.
    """
    U = _fraction(speed, "swimming speed U (m/s)")
    L = _fraction(length, "body length L (m)")
    if not (U > 0 and L > 0):
        raise ConfigError(f"swimming speed {U!r} m/s and length {L!r} m must be positive")
    law = preset.frequency
    if law.kind == "linear":
        return law.slope * U / L + law.intercept
    return law.strouhal * U / (2.0 * tail_amplitude(preset) * L)


def strouhal_number(tail_half_amplitude: float, frequency: float, speed: float) -> float:
    """Strouhal number ``St = f · 2A / U`` (``2A`` the peak-to-peak tail excursion).

    Parameters
    ----------
    tail_half_amplitude : float
        Tail half-amplitude ``A`` (m).
    frequency : float
        Tail-beat frequency (Hz).
    speed : float
        Swimming speed (m/s), positive.

    Returns
    -------
    float
    """
    U = _fraction(speed, "swimming speed U (m/s)")
    if not U > 0:
        raise ConfigError(f"swimming speed U = {U!r} m/s: must be positive")
    return float(frequency) * 2.0 * float(tail_half_amplitude) / U


@dataclass(frozen=True)
class SwimmingFigures:
    """What a run prints about its wave at a swimming speed.

    Attributes
    ----------
    tail_amplitude : float
        Tail half-amplitude ``A/L`` of the wave as run (frame of the fix point).
    wavelength : float
        ``λ / L``.
    speed : float
        Swimming speed (m/s).
    frequency : float
        Tail-beat frequency (Hz), given or from the preset's law.
    strouhal : float
        ``f · 2A / U``.
    frequency_source : str
        ``"given"`` or the law's source.
    """

    tail_amplitude: float
    wavelength: float
    speed: float
    frequency: float
    strouhal: float
    frequency_source: str

    def line(self) -> str:
        """One line for the terminal."""
        lam = "inf" if math.isinf(self.wavelength) else f"{self.wavelength:.3g} L"
        return (f"tail-beat amplitude {self.tail_amplitude:.3g} L (peak to peak "
                f"{2 * self.tail_amplitude:.3g} L), wavelength {lam}, Strouhal "
                f"{self.strouhal:.3g} at U = {self.speed:.3g} m/s and f = {self.frequency:.3g} Hz")


def swimming_figures(preset: Preset, length: float, speed: float, *,
                     frequency: float | None = None,
                     fix_fraction: float | None = None) -> SwimmingFigures:
    """Tail-beat amplitude, wavelength and Strouhal number of a preset at a swimming speed.

    Parameters
    ----------
    preset : Preset
        The preset.
    length : float
        Body length (m).
    speed : float
        Swimming speed (m/s).
    frequency : float, optional
        Tail-beat frequency (Hz); default the preset's law
        (:func:`tail_beat_frequency`).
    fix_fraction : float, optional
        The body's ``x_f / L``.

    Returns
    -------
    SwimmingFigures
        Amplitude measured on the wave as run (:func:`wave_figures`), the
        preset's wavelength, and ``St = f · 2A L / U``.
    """
    xf = fix_fraction_of(preset, fix_fraction)
    figs = wave_figures(lambda u, t: body_wave(preset, u, t, fix_fraction=xf), 1.0 - xf)
    if frequency is None:
        f_hz, src = tail_beat_frequency(preset, speed, length), preset.frequency.source
    else:
        f_hz, src = _fraction(frequency, "motion.frequency (Hz)"), "given"
    L = _fraction(length, "body length L (m)")
    st = strouhal_number(figs.tail_amplitude * L, f_hz, speed)
    return SwimmingFigures(tail_amplitude=figs.tail_amplitude, wavelength=preset.wavelength,
                           speed=float(speed), frequency=f_hz, strouhal=st,
                           frequency_source=src)
