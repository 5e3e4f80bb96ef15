"""The error type for bad user input, and the checks that raise it (lowest layer).

Everything a user can fix (a vehicle or sweep file, a command-line option, an argument of a
public function, a request too large for this machine, a vehicle too ill-conditioned to
compute) raises :class:`InputError`; the CLI prints its message and exits with status 2. Any
other exception is a bug. Each check has one helper here so that it reads the same in every
command and function ("speed must be finite and > 0 m/s, got -1.0").
"""

from __future__ import annotations

import math
import os
import warnings
from contextlib import contextmanager


class InputError(ValueError):
    """Bad user input: the message says what is wrong and, where it helps, what to do.

    A ValueError, so that callers catching ValueError keep working.
    """


class IllConditionedError(InputError):
    """A result failed its self-check: its residual exceeds the documented tolerance
    (docs/model.md, "Self-checks"), so the input is too ill-conditioned for a trustworthy
    number. The message names the computation, the residual and the tolerance."""


# Sane bounds of scalar arguments, shared by the library and the CLI (documented in README).
MAX_SPEED_M_S = 1e4
"""Highest vehicle speed [m/s] accepted (any road vehicle is far below; beyond it the road
filters' corner frequencies (2 pi n V)^2 leave double precision)."""
SPATIAL_FREQUENCY_RANGE = (1e-6, 1e3)
"""Accepted road spatial frequencies [cycles/m] for band limits: 1000 km to 1 mm wavelengths."""


MAX_WAVENUMBER_RAD_M = 2.0 * math.pi * SPATIAL_FREQUENCY_RANGE[1]
"""Highest sinusoidal-road wavenumber beta [rad/m] accepted (a 1 mm wavelength)."""
MAX_ROAD_HEIGHT_M = 100.0
"""Largest road amplitude |H| [m] accepted (the model is linear; beyond it powers overflow)."""
MAX_DAMPING_SCALE = 1e3
"""Largest factor on the harvester dampings accepted (``--damping-scale``, ``--scales``)."""
MAX_FREQUENCY_HZ = 1e5
"""Highest frequency [Hz] of a frequency response accepted (far above any suspension mode)."""


def _fail(name: str, rule: str, value: object) -> InputError:
    """``{name} must be {rule}, got {value}``; with name "" the sentence starts at "must" (the
    CLI's option parser puts "argument --speed:" in front)."""
    return InputError(f"{name} must be {rule}, got {value!r}".strip())


def _unit(si: str) -> str:
    return f" {si}" if si else ""


def finite(name: str, value: float, si: str = "") -> float:
    """``value`` as a float if it is a finite number, else InputError."""
    rule = f"a finite number{f' ({si})' if si else ''}"
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise _fail(name, rule, value) from None
    if not math.isfinite(number):
        raise _fail(name, rule, value)
    return number


def _signed(name: str, value: float, si: str, strict: bool) -> float:
    rule = f"finite and {'>' if strict else '>='} 0{_unit(si)}"
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise _fail(name, rule, value) from None
    if not (math.isfinite(number) and (number > 0.0 if strict else number >= 0.0)):
        raise _fail(name, rule, value)
    return number


def positive(name: str, value: float, si: str = "", *, maximum: float | None = None) -> float:
    """``value`` if finite and > 0 (and <= ``maximum`` when given), else InputError."""
    return at_most(name, _signed(name, value, si, strict=True), maximum, si)


def non_negative(name: str, value: float, si: str = "", *, maximum: float | None = None) -> float:
    """``value`` if finite and >= 0 (and <= ``maximum`` when given), else InputError."""
    return at_most(name, _signed(name, value, si, strict=False), maximum, si)


def at_most(name: str, value: float, maximum: float | None, si: str = "") -> float:
    """``value`` if ``maximum`` is None or |value| <= maximum, else InputError."""
    if maximum is not None and abs(value) > maximum:
        bound = f"<= {maximum:g}" if value > 0 else f">= {-maximum:g}"
        raise _fail(name, f"{bound}{_unit(si)}", value)
    return value


def count(name: str, value: int, minimum: int = 1) -> int:
    """An integer >= ``minimum`` (a number of points, workers, ...), else InputError."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise _fail(name, f"an integer >= {minimum}", value)
    return value


MAX_GRAVITY_M_S2 = 1e3
"""Largest gravitational acceleration [m/s^2] accepted (a hundred times the Earth's)."""


MIN_GRAVITY_M_S2 = 1e-6
"""Smallest gravitational acceleration [m/s^2] accepted (a small asteroid's); far below it the
static sag under the weight leaves double precision (5e-324 is a subnormal)."""


def gravity(name: str, value: float) -> float:
    """A gravitational acceleration [m/s^2]: finite, in [MIN_GRAVITY_M_S2, MAX_GRAVITY_M_S2]."""
    number = positive(name, value, "m/s^2", maximum=MAX_GRAVITY_M_S2)
    if number < MIN_GRAVITY_M_S2:
        raise _fail(name, f">= {MIN_GRAVITY_M_S2:g} m/s^2", value)
    return number


def speed(name: str, value: float) -> float:
    """A vehicle speed [m/s]: finite, > 0 and <= MAX_SPEED_M_S."""
    return positive(name, value, "m/s", maximum=MAX_SPEED_M_S)


def wavenumber(name: str, value: float) -> float:
    """A road wavenumber beta [rad/m]: finite, > 0 and <= MAX_WAVENUMBER_RAD_M."""
    return positive(name, value, "rad/m", maximum=MAX_WAVENUMBER_RAD_M)


def road_height(name: str, value: float) -> float:
    """A road amplitude H [m]: finite, non-zero (< 0: a dip), |H| <= MAX_ROAD_HEIGHT_M."""
    number = at_most(name, finite(name, value, "m"), MAX_ROAD_HEIGHT_M, "m")
    if number == 0.0:
        raise _fail(name, "non-zero (m; < 0 for a dip)", value)
    return number


def road_amplitude(name: str, value: float) -> float:
    """A sinusoid's amplitude H [m]: finite, > 0 and <= MAX_ROAD_HEIGHT_M."""
    return positive(name, value, "m", maximum=MAX_ROAD_HEIGHT_M)


def damping_scale(name: str, value: float) -> float:
    """A factor on the harvester dampings: finite, >= 0 and <= MAX_DAMPING_SCALE."""
    return non_negative(name, value, maximum=MAX_DAMPING_SCALE)


def frequency(name: str, value: float) -> float:
    """A frequency [Hz] of a response: finite, > 0 and <= MAX_FREQUENCY_HZ."""
    return positive(name, value, "Hz", maximum=MAX_FREQUENCY_HZ)


def spatial_band(name: str, band) -> tuple[float, float]:
    """(lo, hi) [cycles/m] with lo < hi, both within SPATIAL_FREQUENCY_RANGE."""
    lo_min, hi_max = SPATIAL_FREQUENCY_RANGE
    rule = f"two numbers {lo_min:g} <= LO < HI <= {hi_max:g} cycles/m"
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError, OverflowError):
        raise _fail(name, rule, band) from None
    if not lo_min <= lo < hi <= hi_max:  # also False for NaN
        raise _fail(name, rule, band)
    return lo, hi


def ill_conditioned(what: str, err: BaseException | None = None) -> InputError:
    """The error for a computation that failed because the inputs are too ill-conditioned
    (raise it ``from err``); ``what`` names the computation."""
    if err is None:
        detail = ""
    elif isinstance(err, Warning | ArithmeticError):  # "overflow encountered in matmul"
        detail = f" ({str(err).strip()})"
    else:
        detail = f" ({type(err).__name__}: {str(err).strip()})"
    return IllConditionedError(
        f"{what} failed{detail}: the system is too ill-conditioned to solve in double "
        "precision; check the vehicle's magnitudes (masses, stiffnesses, dampings, positions)"
    )


@contextmanager
def solving(what: str, failures: tuple[type[BaseException], ...] = (ArithmeticError,)):
    """Run a numerical solve (Lyapunov, Riccati, ...) on user data: a warning from it (e.g.
    slycot's "solution may be inaccurate") or one of ``failures`` becomes
    :func:`ill_conditioned` InputError naming ``what``."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for category in (DeprecationWarning, PendingDeprecationWarning, FutureWarning):
            warnings.simplefilter("default", category)  # about the API, not the numbers
        try:
            yield
        except (Warning, *failures) as err:
            raise ill_conditioned(what, err) from err


# --- Memory -----------------------------------------------------------------------------------

GIB = 2.0**30
MEMORY_FRACTION = 0.5
"""Share of this machine's physical memory one request may use."""


def physical_memory_bytes() -> float:
    """Physical memory of this machine [bytes] (inf where the OS does not say)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE")) * float(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return math.inf


def check_memory(n_bytes: float, request: str, hint: str) -> None:
    """Refuse a request whose arrays would need more than MEMORY_FRACTION of physical memory.

    ``n_bytes`` is the estimate of what the request allocates; ``request`` describes it (e.g.
    "3e12 time steps of 28 states") and ``hint`` says how to make it smaller.
    """
    budget = MEMORY_FRACTION * physical_memory_bytes()
    if not n_bytes <= budget:
        raise InputError(
            f"{request} needs about {n_bytes / GIB:.3g} GiB of memory, more than "
            f"{MEMORY_FRACTION:.0%} of this machine's {physical_memory_bytes() / GIB:.3g} GiB; "
            f"{hint}"
        )
