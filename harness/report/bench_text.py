"""`harness bench`'s measurement as text: the checks against the harness's performance targets and the markdown
table docs/benchmark.md and the report's appendix show (harness/bench/ measures; this only reads bench.json)."""

from __future__ import annotations

from typing import Any

LOOP_NAMES = ("harness-sac", "sb3-sac", "cleanrl-style-sac")  # harness/bench/loops.py::LOOPS
BENCH_FILE = "bench.json"
TABLE_FILE = "bench.md"

# The performance the harness aims for; the table says whether each holds on the machine that ran it.
TARGETS = {
    "sac_vs_sb3_1_thread": 1.25,
    "sac_vs_sb3_2_threads": 1.45,
    "sac_update_over_floor": 1.4,
    "s2ac_update_over_sac": 6.0,                 # against the harness's SAC (batch 256)
    "s2ac_update_over_sac_same_batch": 6.0,      # against SAC at S2AC's batch (100)
    "startup_s": 3.0,
    "dag_build_s": 10.0,
    "aggregate_s": 30.0,
    "s2ac_unrolled_over_amortized_acting": 3.0,  # S2AC paper Sec. 3.4: amortized inference about 3x faster
}


def _ratio(report: dict[str, Any], threads: str) -> float | None:
    loops = report["loops"]
    if threads not in loops["harness-sac"]:
        return None
    return loops["harness-sac"][threads]["median"] / loops["sb3-sac"][threads]["median"]


def checks(report: dict[str, Any]) -> list[dict[str, Any]]:
    updates, overheads = report["updates"], report["overheads"]
    measured = {
        "sac_vs_sb3_1_thread": _ratio(report, "1"),
        "sac_vs_sb3_2_threads": _ratio(report, "2"),
        "sac_update_over_floor": updates["sac_update_ms"] / updates["sac_floor_ms"],
        "s2ac_update_over_sac": updates["s2ac_update_ms"] / updates["sac_update_ms"],
        "s2ac_update_over_sac_same_batch": updates["s2ac_update_ms"] / updates["sac_at_s2ac_batch_update_ms"],
        "startup_s": overheads["startup_s"]["median"],
        "dag_build_s": overheads["dag_build_s"],
        "aggregate_s": overheads["aggregate_s"],
        "s2ac_unrolled_over_amortized_acting": updates["s2ac_act_ms"] / updates["s2ac_amortized_act_ms"],
    }
    higher_is_better = {"sac_vs_sb3_1_thread", "sac_vs_sb3_2_threads", "s2ac_unrolled_over_amortized_acting"}
    rows = []
    for name, target in TARGETS.items():
        value = measured[name]
        if value is None:
            continue
        met = value >= target if name in higher_is_better else value <= target
        rows.append({"check": name, "value": value, "target": target,
                     "direction": ">=" if name in higher_is_better else "<=", "met": met})
    return rows


def markdown(report: dict[str, Any]) -> str:
    s = report["settings"]
    lines = [
        f"# harness bench ({s['task']}, {s['steps']} timed env steps after {s['warmup']} random ones, "
        f"{s['repeats']} interleaved repetitions)",
        "",
        f"Machine: {report['machine']['platform']}; Python {report['machine']['python']}.",
        "",
        "| loop | threads | env steps/s, median (min–max) | vs SB3 |",
        "|---|---|---|---|",
    ]
    for name, by_threads in report["loops"].items():
        for threads, spread in by_threads.items():
            sb3 = report["loops"]["sb3-sac"][threads]["median"]
            lines.append(f"| {name} | {threads} | {spread['median']:.1f} ({spread['min']:.1f}–{spread['max']:.1f}) | "
                         f"{spread['median'] / sb3:.2f}× |")
    u = report["updates"]
    lines += [
        "",
        "| update (one thread, no env) | ms |",
        "|---|---|",
        f"| SAC, batch 256 | {u['sac_update_ms']:.2f} |",
        f"| its floor: target pass {u['floor_target_ms']:.2f} + critic fwd/bwd {u['floor_critic_ms']:.2f} + "
        f"actor fwd/bwd {u['floor_actor_ms']:.2f} | {u['sac_floor_ms']:.2f} |",
        f"| SAC, batch {int(u['s2ac_batch'])} (the S2AC authors' baseline) | {u['sac_at_s2ac_batch_update_ms']:.2f} |",
        f"| S2AC, m = {int(u['s2ac_m'])}, L = {int(u['s2ac_svgd_steps'])}, batch {int(u['s2ac_batch'])} | "
        f"{u['s2ac_update_ms']:.2f} |",
    ]
    lines += [
        f"| S2AC acting (evaluation), unrolled sampler | {u['s2ac_act_ms']:.2f} |",
        f"| S2AC acting, amortized network (Sec. 3.4) | {u['s2ac_amortized_act_ms']:.2f} |",
    ]
    if "sac_update_bf16_ms" in u:  # options measured, not defaults
        lines.append(f"| SAC, batch 256, bf16 matmuls (`--matmul-precision medium`) | {u['sac_update_bf16_ms']:.2f} |")
    if "s2ac_update_bf16_ms" in u:
        lines.append(f"| S2AC, bf16 matmuls (`--matmul-precision medium`) | {u['s2ac_update_bf16_ms']:.2f} |")
    if u.get("sac_update_compiled_ms") is not None:
        lines.append(f"| SAC, batch 256, torch.compile'd networks (compiling took {u['sac_compile_s']:.0f} s) | "
                     f"{u['sac_update_compiled_ms']:.2f} |")
    elif "sac_compile_error" in u:
        lines.append(f"| SAC, torch.compile'd networks | failed: {u['sac_compile_error']} |")
    if "gemm_gflops" in u:
        lines += ["", _arithmetic_sentence(u)]
    o = report["overheads"]
    lines += [
        "",
        f"Overheads: DAG build (all claims, paper budget) {o['dag_build_s']:.1f} s; `harness run` start-up "
        f"(process start to first env step) {o['startup_s']['median']:.2f} s; aggregation of {o['aggregate_shape']} "
        f"{o['aggregate_s']:.1f} s" + (f", its figures {o['figures_s']:.1f} s." if "figures_s" in o else
                                       " (figures included: measured before they were a stage of their own)."),
        "",
        "| check | measured | target | met |",
        "|---|---|---|---|",
    ]
    for row in report["checks"]:
        lines.append(f"| {row['check']} | {row['value']:.2f} | {row['direction']} {row['target']} | "
                     f"{'yes' if row['met'] else '**no**'} |")
    return "\n".join(lines) + "\n"


def _arithmetic_sentence(u: dict[str, Any]) -> str:
    """What the matmul arithmetic alone costs: a floor under any implementation of the same computation."""
    rate = u["gemm_gflops"]
    sac, s2ac, sac_small = u["sac_update_gflop"], u["s2ac_update_gflop"], u["sac_at_s2ac_batch_update_gflop"]
    return (f"Arithmetic (matmul GFLOP per update, forward and backward, counted by torch.utils.flop_counter; time "
            f"at this machine's one-thread fp32 matmul speed, {rate:.0f} GFLOP/s): SAC {sac:.2f} GFLOP "
            f"({1000 * sac / rate:.1f} ms), SAC at batch {int(u['s2ac_batch'])} {sac_small:.2f} GFLOP "
            f"({1000 * sac_small / rate:.1f} ms), S2AC {s2ac:.2f} GFLOP ({1000 * s2ac / rate:.1f} ms): S2AC's "
            f"arithmetic alone is {s2ac / sac:.1f}× SAC's and {s2ac / sac_small:.1f}× SAC's at the same batch. "
            f"The measured updates run at {1000 * sac / u['sac_update_ms']:.0f} (SAC) and {1000 * s2ac / u['s2ac_update_ms']:.0f} "
            f"(S2AC) GFLOP/s.")
