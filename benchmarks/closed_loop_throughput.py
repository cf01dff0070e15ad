"""Closed-loop throughput, the SciPy baseline and the gradient's cost, as Markdown tables.

    python benchmarks/closed_loop_throughput.py [--batches 1,64,1024] [--duration 10]

Each configuration runs `servopneu bench --json` in its own process, because the precision
(float64/float32) and the number of XLA CPU devices are fixed when a process starts: 1 device,
and one virtual device per core (`--xla_force_host_platform_device_count`, the batch sharded
over them). The SciPy baseline and the gradient run once, in float64 on one device. Paste the
output into benchmarks/RESULTS.md.
"""

import argparse
import json
import os
import subprocess
import sys


def bench(args, devices):
    env = dict(os.environ)
    env.pop("XLA_FLAGS", None)
    if devices > 1:
        env["XLA_FLAGS"] = f"--xla_force_host_platform_device_count={devices}"
    command = [sys.executable, "-c", "import sys; from servopneu_jax.cli.main import main; "
               "sys.exit(main())", "bench", "--json", *args]
    done = subprocess.run(command, capture_output=True, text=True, env=env, check=True)
    return json.loads(done.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--batches", default="1,64,1024")
    parser.add_argument("--duration", default="10")
    parser.add_argument("--conventional", default="0.5")
    options = parser.parse_args()
    cores = os.cpu_count()
    rows, first = [], None
    for dtype in ("float64", "float32"):
        for devices in sorted({1, cores}):
            for batch in options.batches.split(","):
                report = bench(["--batch", batch, "--duration", options.duration,
                                "--dtype", dtype, "--conventional", "0"], devices)
                first = first or report
                rows.append(report)
                print(f"measured batch {batch} {dtype} on {devices} device(s): "
                      f"{report['sim_seconds_per_second']:.0f} sim s/s", file=sys.stderr)
    baseline = bench(["--batch", "1", "--duration", "2", "--repeats", "1",
                      "--conventional", options.conventional, "--gradient"], 1)
    short = bench(["--batch", "1", "--duration", "2", "--repeats", "1", "--conventional", "0",
                   "--gradient", "--gradient-duration", "2.5"], 1)["gradient"]
    conventional = baseline["conventional"]["sim_seconds_per_second"]
    machine = first["machine"]
    print(f"Machine: {machine['cpu_count']} cores, {machine['machine']}, "
          f"{machine['device_kind']} ({machine['platform']}), jax {machine['jax']}.")
    print()
    print(f"Closed loop (full model, sensors + noise, Kalman, two-valve controller, 1 kHz, "
          f"10 substeps), {options.duration} s per scenario. SciPy baseline (Radau per 1 ms "
          f"sample, rtol 1e-6, batch 1): {conventional:.4f} simulated s per s; its positions "
          f"agree with the fast loop to "
          f"{1e6 * baseline['conventional']['max_position_difference_m']:.2f} um.")
    print()
    print("| dtype | devices | batch | compile s | run s | simulated s per s | x SciPy |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['dtype']} | {r['devices']} | {r['batch']} | {r['compile_s']:.1f} | "
              f"{r['run_s']:.3f} | {r['sim_seconds_per_second']:.0f} | "
              f"{r['sim_seconds_per_second'] / conventional:.0f} |")
    gradient = baseline["gradient"]
    print()
    print(f"Gradient of a batch-{gradient['batch']}, {gradient['duration_s']:g}-s tracking loss "
          f"over the 10 two-valve gains (float64, 1 device):")
    print()
    print("| pass | compile s | run s | peak XLA buffers MiB |")
    print("|---|---|---|---|")
    for name in ("forward", "gradient"):
        part = gradient[name]
        print(f"| {name} | {part['compile_s']:.1f} | {part['run_s']:.2f} | "
              f"{part['peak_bytes'] / 2**20:.0f} |")
    print(f"\nGradient time / forward time: {gradient['time_ratio']:.1f}. The same at "
          f"{short['duration_s']:g} s: {short['time_ratio']:.1f}, peak "
          f"{short['gradient']['peak_bytes'] / 2**20:.0f} MiB (memory grows linearly with the "
          "horizon: the checkpointed scan keeps one carry per sample).")


if __name__ == "__main__":
    main()
