"""The figures of ``ridelab simulate --plot`` with matplotlib (optional: ``pip install
matplotlib``): ``ridelab.plot.run(run)`` or ``run.plot()``.

One panel per signal of the run's trace over time ``t`` (s), as the command line draws
them: the body and the road, the body's acceleration, the suspension travel (mm), the
dynamic tire force, the command (the law's output and what the actuator applied), the
ISO 2631 weighted acceleration and the sliding variable when the run has them; for the
half car the heave, the pitch and each axle's travel, tire force and command.
"""

from typing import Any, List, Sequence, Tuple

# (title, unit, scale, [(column, label)]) — a panel is drawn when the trace has one of its
# columns and not every value of them is 0 (a_w without the comfort filter, σ of a law
# without a sliding variable)
Panel = Tuple[str, str, float, Sequence[Tuple[str, str]]]

PANELS: List[Panel] = [
    ("body displacement and road", "m", 1.0, [("y0", "y0 (road)"), ("ys", "ys (body)")]),
    ("body acceleration", "m/s²", 1.0, [("ys_ddot", "ys_ddot")]),
    ("suspension travel", "mm", 1e3, [("suspension_travel", "ys − yus")]),
    ("dynamic tire force", "N", 1.0, [("tire_force", "kt·(yus − y0)")]),
    ("command", "N", 1.0, [("u_cmd", "u_cmd (law)"), ("u", "u (applied)")]),
    ("ISO 2631 weighted acceleration", "m/s²", 1.0, [("a_w", "a_w")]),
    ("sliding variable", "m/s", 1.0, [("sigma", "σ")]),
    # the half car (docs/model.md §14)
    ("heave and roads", "m", 1.0, [("y_front", "y0 front"), ("y_rear", "y0 rear"), ("z", "z (body)")]),
    ("pitch", "rad", 1.0, [("theta", "θ")]),
    ("suspension travel", "mm", 1e3, [("travel_front", "front"), ("travel_rear", "rear")]),
    ("dynamic tire force", "N", 1.0, [("tire_force_front", "front"), ("tire_force_rear", "rear")]),
    ("command", "N", 1.0, [("u_front", "front"), ("u_rear", "rear")]),
]


def panels(trace: Any) -> List[Panel]:
    """The panels of ``PANELS`` that ``trace`` (a dict of arrays) has something to show."""
    shown = []
    for title, unit, scale, lines in PANELS:
        present = [(c, label) for c, label in lines if c in trace]
        if any(bool((trace[c] != 0).any()) for c, _ in present):
            shown.append((title, unit, scale, present))
    return shown


def run(run: Any) -> Any:
    """A ``matplotlib.figure.Figure`` of ``run`` (a ``ridelab.Run``): the panels of
    ``panels(run.trace)`` stacked over a shared time axis, titled with the controller and
    the sample time."""
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError(
            "Run.plot draws with matplotlib, which is not installed: pip install matplotlib"
        ) from e
    trace = run.trace
    indicators = run.indicators
    shown = panels(trace)
    fig, axes = plt.subplots(
        len(shown), 1, sharex=True, figsize=(8.0, 2.2 * len(shown)), squeeze=False
    )
    t = trace["t"]
    for ax, (title, unit, scale, lines) in zip(axes[:, 0], shown):
        for column, label in lines:
            ax.plot(t, trace[column] * scale, label=label, linewidth=1.0)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        if len(lines) > 1:
            ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(
        f"{indicators.get('controller', '?')}, Ts = {indicators.get('sample_time', '?')} s"
    )
    fig.tight_layout()
    return fig
