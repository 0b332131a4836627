"""Figures of the reproduction, drawn with matplotlib's Agg backend: each as PNG (what the report
embeds) and as SVG beside it (vector, for papers and slides)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

LABELS = {
    "alpha": r"$\alpha$ = 1 rad",
    "eta_te": r"$\eta_{te}$ = 1 rad",
    "eta_le": r"$\eta_{le}$ = 1 rad",
}
STYLES = {"alpha": "-", "eta_te": "--", "eta_le": "-."}


def _save(fig: Any, out: Path, name: str) -> str:
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    fig.savefig(path.with_suffix(".svg"))
    plt.close(fig)
    return name


def _step_lift(data: dict[str, Any], ylim: float, ylabel: str, title: str) -> tuple[Any, Any]:
    """Lift after unit steps against tau (Figs. 3, 5a); returns the figure and axes."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    tau = data["tau"]
    for k, cl in data["cl"].items():
        ax.plot(tau[1:], cl[1:], STYLES[k], label=LABELS[k])
    ax.set_xlim(0, tau[-1])
    ax.set_ylim(0, ylim)
    ax.set_xlabel(r"$\tau = tU/c$")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return fig, ax


def _pressure(
    x: Any, dp: dict[str, Any], ylim: tuple[float, float], xlabel: str, title: str
) -> Any:
    """Steady chordwise pressure for each unit input (Figs. 4, 5b); returns the figure."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, v in dp.items():
        ax.plot(x, v, STYLES[k], marker=".", label=LABELS[k])
    ax.set_ylim(*ylim)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$\Delta p / \rho U^2$")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    return fig


def fig3(data: dict[str, Any], out: Path) -> str:
    """Fig. 3: 2-D lift after unit steps, with Wagner's function for the alpha step."""
    fig, ax = _step_lift(
        data, 7.5, r"$C_L$", "Fig. 3: thin airfoil, lift after a step (km = 40, 160 wake elements)"
    )
    ax.plot(
        data["tau"], data["wagner"], ":", color="k", label=r"2$\pi$ Wagner $\phi(2\tau)$ (Jones)"
    )
    ax.legend()
    return _save(fig, out, "fig3_airfoil_step_lift.png")


def fig4(data: dict[str, Any], out: Path) -> str:
    """Fig. 4: steady chordwise pressure of the airfoil."""
    fig = _pressure(
        data["x"],
        data["dp"],
        (-3, 15),
        r"$\bar x = x/c$",
        r"Fig. 4: thin airfoil, steady pressure ($\tau \to \infty$)",
    )
    return _save(fig, out, "fig4_airfoil_pressure.png")


def fig5(data: dict[str, Any], out: Path) -> list[str]:
    """Fig. 5a/b: 3-D wing, total lift after unit steps and steady pressure near midspan."""
    fig, ax = _step_lift(
        data, 2.2, r"$C_L$ (right wing)", "Fig. 5a: 3-D wing, total lift after a step"
    )
    ax.legend()
    a = _save(fig, out, "fig5a_wing_step_lift.png")
    fig = _pressure(
        data["x"],
        data["dp_mid"],
        (-3, 6),
        r"$\bar x$",
        f"Fig. 5b: 3-D wing, steady pressure at span station y = {data['mid_y']:.2f}",
    )
    return [a, _save(fig, out, "fig5b_wing_midspan_pressure.png")]


def fig6(data: dict[str, Any], out: Path) -> list[str]:
    """Fig. 6a/b: 3-D wing, local lift and moment (about c/4) along the span."""
    names = []
    for key, ylabel, fname, title in (
        ("cl_local", r"$C_{l,local}$", "fig6a_wing_local_lift.png", "Fig. 6a: local lift"),
        (
            "cm_local",
            r"$C_{m,local}$ about c/4",
            "fig6b_wing_local_moment.png",
            "Fig. 6b: local moment",
        ),
    ):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for k, v in data[key].items():
            ax.plot(data["y"], v, STYLES[k], marker="o", label=LABELS[k])
        ax.set_xlabel("y (fraction of span from the root)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.legend()
        ax.grid(alpha=0.3)
        names.append(_save(fig, out, fname))
    return names


def rolling_figs(data: dict[str, Any], out: Path) -> list[str]:
    """Figs. 7-9: RE, twist per eta_te and P_tilde against lambda for each r."""
    names = []
    lam = data["lam"]
    for key, ylabel, fname, title in (
        ("RE", "RE", "fig7_rolling_effectiveness.png", "Fig. 7: rolling effectiveness"),
        ("twist", r"$\alpha / \eta_{te}$", "fig8_twist.png", "Fig. 8: elastic twist"),
        (
            "P_tilde",
            r"$\tilde P$ (per rad of $\eta_{te}$)",
            "fig9_p_tilde.png",
            r"Fig. 9: normalised roll rate $\tilde P$",
        ),
    ):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for r, v in data[key].items():
            if key == "P_tilde" and r not in ("3", "2", "0", "-2"):
                continue
            ax.plot(lam, v, label=f"r = {r}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel(r"$\lambda = \rho U^2 c^3 / K_\alpha$")
        ax.set_ylabel(ylabel)
        if key == "RE":
            ax.set_ylim(-1.5, 2.5)
        ax.set_title(title + " (numerical study, M_d = 0)")
        ax.legend(ncol=2)
        ax.grid(alpha=0.3)
        names.append(_save(fig, out, fname))
    return names


FIG_NUMBERS = {
    ("0", False): 10,
    ("0", True): 11,
    ("1", False): 12,
    ("1", True): 13,
    ("-1", False): 14,
    ("-1", True): 15,
}


def experiment_figs(data: dict[str, Any], printed: dict[str, Any], out: Path) -> list[str]:
    """Figs. 10-17: steady roll rate against U with and without friction, flexible and rigid."""
    names = []
    u = data["U"]
    for (r, locked), num in FIG_NUMBERS.items():
        c = data["curves"][r]
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        ax.plot(u, c[(locked, False)], "--", label="theory, no friction")
        ax.plot(u, c[(locked, True)], "-", label="theory, paper's M_d")
        p = printed[r]
        ax.axvline(p["start_speed"], color="g", ls=":", label=f"paper start {p['start_speed']} m/s")
        if not locked:
            ax.axvline(
                p["reversal_speed_no_friction"],
                color="r",
                ls=":",
                label=f"paper reversal {p['reversal_speed_no_friction']} m/s",
            )
            ax.axvspan(*p["friction_band"], color="r", alpha=0.1, label="paper friction band")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("U (m/s)")
        ax.set_ylabel("p (rad/s, paper sign)")
        kind = "rigid" if locked else "flexible"
        ax.set_title(f"Fig. {num}: r = {r}, {kind}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        names.append(_save(fig, out, f"fig{num}_roll_rate_r{r}_{kind}.png"))
    for locked, num in ((False, 16), (True, 17)):
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for r in ("-1", "0", "1"):
            line = ax.plot(u, data["curves"][r][(locked, True)], label=f"r = {r}, friction")[0]
            ax.plot(u, data["curves"][r][(locked, False)], "--", color=line.get_color(), lw=0.8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("U (m/s)")
        ax.set_ylabel("p (rad/s, paper sign)")
        kind = "rigid" if locked else "flexible"
        ax.set_title(f"Fig. {num}: summary, {kind} (dashed: no friction)")
        ax.legend()
        ax.grid(alpha=0.3)
        names.append(_save(fig, out, f"fig{num}_summary_{kind}.png"))
    return names


def gearing_fig(data: dict[str, Any], out: Path) -> str:
    """Adaptive gearing (max roll within the limits) against every fixed r."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for r, p in data["fixed"].items():
        ax.plot(data["U"], p, "--", lw=0.9, label=f"fixed r = {r}")
    ax.plot(data["U"], data["adaptive"], "k-", lw=2, label="adaptive (max roll)")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("U (m/s)")
    ax.set_ylabel("p (rad/s, paper sign)")
    ax.set_title(r"Adaptive gearing vs fixed r, $|\eta_{te}|, |\eta_{le}| \leq 5$ deg, no friction")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    return _save(fig, out, "gearing_adaptive_vs_fixed.png")
