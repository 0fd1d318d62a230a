"""The steps Hairer's own DOP853 takes, for src/integrator/dop853.rs's test against it.

Hairer's Fortran `dop853.f` is what SciPy's `ode(f).set_integrator("dop853")` ran up to
SciPy 1.16. SciPy 1.17 replaced it by a C translation whose rejected step is shortened by
`h / min(facc1, facc1 / safe)` where `dop853.f` has `h / min(facc1, fac11 / safe)`: every
rejection there shrinks the step by the full factor, and its step counts are not Hairer's. So
the reference is SciPy 1.16.3:

    python3 -m venv /tmp/hairer && /tmp/hairer/bin/pip install scipy==1.16.3
    /tmp/hairer/bin/python tests/reference/hairer_dop853.py

It prints, for each problem, what `dop853.f` reports (NSTEP: every step tried; NACCPT:
accepted; NREJCT: rejected after the first acceptance — the code does not count those before),
the ends of the first accepted steps and the state at the end, at 17 digits. Hairer's defaults
throughout (SciPy's own differ: its dfactor is 0.3): safety 0.9, step ratio in [0.333, 6], no
stabilisation (beta 0), the first step by HINIT.
"""

import scipy
from scipy.integrate import ode

MU = 0.012277471


def arenstorf(t, y):
    """The restricted three-body problem's periodic orbit (Hairer et al. I, §II.0)."""
    mup = 1.0 - MU
    d1 = ((y[0] + MU) ** 2 + y[1] ** 2) ** 1.5
    d2 = ((y[0] - mup) ** 2 + y[1] ** 2) ** 1.5
    return [
        y[2],
        y[3],
        y[0] + 2.0 * y[3] - mup * (y[0] + MU) / d1 - MU * (y[0] - mup) / d2,
        y[1] - 2.0 * y[2] - mup * y[1] / d1 - MU * y[1] / d2,
    ]


def van_der_pol(t, y):
    """Van der Pol's oscillator at mu = 5."""
    return [y[1], 5.0 * (1.0 - y[0] ** 2) * y[1] - y[0]]


def oscillator(t, y):
    """The harmonic oscillator."""
    return [y[1], -y[0]]


PROBLEMS = [
    ("arenstorf", arenstorf, [0.994, 0.0, 0.0, -2.00158510637908252240537862224],
     17.0652165601579625588917206249, 1e-7, 1e-7),
    ("van_der_pol", van_der_pol, [2.0, 0.0], 20.0, 1e-6, 1e-6),
    ("oscillator", oscillator, [1.0, 0.0], 9.0, 1e-10, 1e-12),
]


def main():
    assert scipy.__version__ == "1.16.3", "the reference is SciPy 1.16.3's dop853.f"
    for name, field, y0, t_end, rtol, atol in PROBLEMS:
        ends = []
        # Hairer's defaults, passed as such: SciPy's own dfactor is 0.3.
        solver = ode(field).set_integrator(
            "dop853", rtol=rtol, atol=atol, nsteps=10**6,
            safety=0.9, dfactor=0.333, ifactor=6.0, beta=0.0,
        )
        solver.set_solout(lambda t, y: ends.append(t))
        solver.set_initial_value(y0, 0.0)
        y = solver.integrate(t_end)
        nfcn, nstep, naccpt, nrejct = solver._integrator.iwork[16:20]
        print(f"{name}: NSTEP {nstep} NACCPT {naccpt} NREJCT {nrejct} NFCN {nfcn}")
        print("  first step ends:", ", ".join(repr(t) for t in ends[1:9]))
        print("  end state:", ", ".join(repr(float(v)) for v in y))


if __name__ == "__main__":
    main()
