"""How the IRIS controllers fare with real sensors: errors against noise level and delay.

    python benchmarks/sensor_sweep.py [--out docs/figures] [--backend auto] [--quick]

Runs each IRIS controller (two-stage known, adaptive + robust with the wrong model,
rigid baseline on link angles) on its scenario with

* **noise**: the realistic sensors of ``iris-known-sensors`` (docs/sensors.md) with
  every noise level times 0, 0.5, 1, 2, 5, 10 and no delay (the 17-bit encoders
  and the differenced, filtered rates stay: factor 0 shows what they cost alone);
* **delay**: otherwise exact sensors (no noise, no quantisation, rates measured)
  read 0 ... 5 control ticks late, and the realistic sensors with that delay.

and records the paper's error measures after the settle time (max |q - q_d|,
max |lambda - lambda_d|), max |u| and the run status (flexjoint.analysis.status). Writes,
atomically, ``sensors_noise.png``, ``sensors_delay.png`` and ``sensors_sweep.json``
under ``--out`` and prints a Markdown table. Nothing is tuned: the levels are fixed
in flexjoint/sensors/presets.py before any run.
"""

from __future__ import annotations

import argparse
import io
import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from flexjoint.analysis.metrics import run_metrics  # noqa: E402
from flexjoint.analysis.status import DEFAULT_SETTLE  # noqa: E402
from flexjoint.files import write_bytes, write_text  # noqa: E402
from flexjoint.scenarios import build  # noqa: E402
from flexjoint.scenarios.sensing import iris_sensors, panda_sensors  # noqa: E402
from flexjoint.sensors import Sensors  # noqa: E402

CONTROLLERS = {
    "two-stage, known": "iris-known",
    "adaptive + robust, wrong model": "iris-adaptive-robust",
    "rigid baseline (rotor angles)": "iris-rigid-rotor",
}
NOISE_FACTORS = (0.0, 0.5, 1.0, 2.0, 5.0, 10.0)
DELAYS = (0, 1, 2, 3, 4, 5)


def components() -> dict[str, Sensors]:
    """The realistic sensors taken apart (no delay): which part does what."""
    r = iris_sensors().with_delay(0)
    rates = {"dq": r.dq, "dtau_s": r.dtau_s, "dlam": r.dlam, "dqm": r.dqm}
    return {
        "encoders only (rates exact)": Sensors(q=r.q, qm=r.qm),
        "differenced rates only": Sensors(**rates),
        "encoders + differenced rates": Sensors(q=r.q, qm=r.qm, **rates),
        "noise only (rates exact)": Sensors(tau_s=r.tau_s, lam=r.lam, seed=r.seed),
        "noise + differenced rates": Sensors(tau_s=r.tau_s, lam=r.lam, **rates),
        "all (realistic, no delay)": r,
    }


def one_run(scenario: str, sensors: Sensors | None, backend: str, duration: float | None) -> dict:
    built = build(scenario, duration, backend=backend)
    log = built.simulate(sensors=sensors, progress=False, raise_on_divergence=False)
    m = run_metrics(log, min(DEFAULT_SETTLE, 0.6 * built.duration))
    return {
        "tracking": m.max_tracking_error,
        "force": m.max_force_error,
        "input": m.max_input,
        "status": m.status,
        "backend": log.metadata["plant_backend"],
    }


def panda_settings() -> dict[str, Sensors | None]:
    """Panda on its table (``panda-table``): the delays and parts that decide it."""
    r = panda_sensors().with_delay(0)
    rates = {"dq": r.dq, "dtau_s": r.dtau_s, "dlam": r.dlam, "dqm": r.dqm}
    return {
        "exact sensors": None,
        **{f"delay {d} (exact)": Sensors().with_delay(d) for d in (1, 2, 3)},
        "encoders only (rates exact)": Sensors(q=r.q, qm=r.qm),
        "differenced rates only": Sensors(**rates),
        "noise only (rates exact)": Sensors(tau_s=r.tau_s, lam=r.lam),
        "all (realistic, no delay)": r,
        "realistic (panda-table-sensors)": panda_sensors(),
    }


def sweep(backend: str, quick: bool) -> dict:
    duration = 1.0 if quick else None
    out: dict = {"noise": {}, "delay": {}, "delay_realistic": {}, "ideal": {}, "parts": {}}
    for label, scenario in CONTROLLERS.items():
        out["ideal"][label] = one_run(scenario, None, backend, duration)
        out["noise"][label] = [
            one_run(scenario, iris_sensors().scaled(f).with_delay(0), backend, duration)
            for f in NOISE_FACTORS
        ]
        out["delay"][label] = [
            one_run(scenario, Sensors().with_delay(d), backend, duration) for d in DELAYS
        ]
        out["delay_realistic"][label] = [
            one_run(scenario, iris_sensors().with_delay(d), backend, duration) for d in DELAYS
        ]
        out["parts"][label] = {
            name: one_run(scenario, sensors, backend, duration)
            for name, sensors in components().items()
        }
        print(f"   {label}: done", flush=True)
    panda_s = 1.0 if quick else 3.0
    out["panda"] = {
        name: one_run("panda-table", sensors, backend, panda_s)
        for name, sensors in panda_settings().items()
    }
    return out


def _value(v: float) -> float:
    return v if math.isfinite(v) else float("nan")


def figure(results: dict, kind: str, xs: tuple, xlabel: str) -> bytes:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    series = [(kind, "-o", "")] + (
        [("delay_realistic", "--s", " (realistic)")] if kind == "delay" else []
    )
    for i, label in enumerate(CONTROLLERS):
        for ax, what in zip(axes, ("tracking", "force"), strict=True):  # exact sensors: dotted
            ax.axhline(_value(results["ideal"][label][what]), color=f"C{i}", ls=":", lw=1)
        for key, style, suffix in series:
            rows = results[key][label]
            for ax, what in zip(axes, ("tracking", "force"), strict=True):
                ys = [_value(r[what]) for r in rows]
                ax.semilogy(
                    xs,
                    ys,
                    style,
                    color=f"C{i}",
                    label=label + suffix,
                    alpha=1.0 if suffix == "" else 0.6,
                )
                for x, r in zip(xs, rows, strict=True):
                    if r["status"].startswith("diverged"):
                        ax.plot([x], [ax.get_ylim()[1]], "kx")
    axes[0].set_ylabel("max |q - q_d| after settle [rad]")
    axes[1].set_ylabel("max |lambda - lambda_d| after settle [N/m]")
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"IRIS with sensors: errors against {kind} (dotted: exact sensors; x: diverged)")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def table(results: dict) -> str:
    lines = ["| controller | setting | max q err [rad] | max lambda err | max u [N m] | status |"]
    lines.append("| --- | --- | ---: | ---: | ---: | --- |")
    for label in CONTROLLERS:
        r = results["ideal"][label]
        rows = [("exact sensors", r)]
        rows += [
            (f"noise x{f:g}", r)
            for f, r in zip(NOISE_FACTORS, results["noise"][label], strict=True)
        ]
        rows += [
            (f"delay {d} (exact)", r) for d, r in zip(DELAYS, results["delay"][label], strict=True)
        ]
        rows += [
            (f"delay {d} (realistic)", r)
            for d, r in zip(DELAYS, results["delay_realistic"][label], strict=True)
        ]
        rows += list(results["parts"][label].items())
        for setting, r in rows:
            lines.append(
                f"| {label} | {setting} | {r['tracking']:.3g} | {r['force']:.3g} | "
                f"{r['input']:.3g} | {r['status']} |"
            )
    for setting, r in results["panda"].items():
        lines.append(
            f"| Panda two-stage, known (3 s) | {setting} | {r['tracking']:.3g} | "
            f"{r['force']:.3g} | {r['input']:.3g} | {r['status']} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="docs/figures", help="folder of the figures and the JSON")
    p.add_argument("--backend", default="auto", choices=("auto", "native", "python"))
    p.add_argument("--quick", action="store_true", help="1 s runs (a smoke test, not findings)")
    args = p.parse_args()
    out = Path(args.out)
    start = time.perf_counter()
    results = sweep(args.backend, args.quick)
    results["levels"] = {"noise_factors": NOISE_FACTORS, "delays": DELAYS}
    results["sensors"] = iris_sensors().to_dict()
    write_bytes(
        out / "sensors_noise.png",
        figure(results, "noise", NOISE_FACTORS, "noise level (x realistic)"),
    )
    write_bytes(
        out / "sensors_delay.png", figure(results, "delay", DELAYS, "delay [control ticks of 1 ms]")
    )
    write_text(out / "sensors_sweep.json", json.dumps(results, indent=1, default=str))
    md = table(results)
    write_text(out / "sensors_sweep.md", md)
    print(md)
    print(f"figures and numbers in {out.resolve()} ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
