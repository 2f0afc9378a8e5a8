"""Running scenario files with the packaged ``nspfem`` command line."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

from .errors import InvalidInput, RunError

__all__ = ["run", "binary_path"]

PathLike = Union[str, os.PathLike]


def binary_path() -> Path:
    """Absolute path of the ``nspfem`` executable :func:`run` uses: the
    environment variable ``NSPFEM_BINARY``, else the copy installed with the
    package (``nspfem/_bin/nspfem``)."""
    env = os.environ.get("NSPFEM_BINARY")
    if env:
        return Path(env).resolve()
    return Path(__file__).resolve().parent / "_bin" / "nspfem"


def run(
    scenario_path: PathLike,
    out: Optional[PathLike] = None,
    end: Optional[float] = None,
    quiet: bool = True,
    no_plots: bool = False,
    no_vtk: bool = False,
    checkpoint_every: Optional[float] = None,
    restart: Optional[PathLike] = None,
    env: Optional[Mapping[str, str]] = None,
    extra_args: Sequence[str] = (),
    timeout: Optional[float] = None,
) -> dict[str, Any]:
    """Runs ``nspfem run SCENARIO --out OUT ...`` and returns its ``summary.json``.

    Args:
        scenario_path: the scenario file (TOML).
        out: output folder (default ``out/<scenario file stem>``); it receives
            ``result.pvd`` and the VTU frames, ``history.csv``, the plots,
            ``summary.json`` (and ``checkpoint.nspfem`` when asked for).
        end: stop at this time (s) instead of the scenario's end (``--end``).
        quiet: hide the progress bar (``--quiet``) and capture the command's
            output (its stderr becomes the error message); when False the
            command writes to this process's stdout/stderr (progress bar, the
            closing summary lines).
        no_plots: do not write PNG plots (``--no-plots``).
        no_vtk: do not write VTK files (``--no-vtk``).
        checkpoint_every: write a checkpoint every T s of simulated time.
        restart: continue from this checkpoint (``--restart``).
        env: variables added to the environment (e.g. ``NSPFEM_OGS_LIB``).
        extra_args: further command-line arguments.
        timeout: seconds before the run is killed (``subprocess.TimeoutExpired``).

    Returns:
        ``summary.json`` as a dict (nodes, steps, times, energies, ``figures``, …).

    Raises:
        nspfem.RunError: (an :class:`nspfem.Error`) when the command fails; its
            message is the command's stderr, ``returncode`` its exit status.
        KeyboardInterrupt: after the run, which got the same Ctrl-C, has
            written its checkpoint and stopped.
    """
    exe = binary_path()
    if not exe.is_file():
        raise RunError(f"the nspfem executable {exe} is missing (reinstall the package, or set NSPFEM_BINARY)", -1, [str(exe)])
    scenario = Path(scenario_path)
    out_dir = Path(out) if out is not None else Path("out") / scenario.stem
    cmd = [str(exe), "run", os.fspath(scenario), "--out", os.fspath(out_dir)]
    for flag, value in (("--end", end), ("--checkpoint-every", checkpoint_every)):
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InvalidInput(f"{flag[2:].replace('-', '_')} must be a number of seconds, got {value!r}")
            cmd += [flag, repr(float(value))]
    if restart is not None:
        cmd += ["--restart", os.fspath(restart)]
    if quiet:
        cmd.append("--quiet")
    if no_plots:
        cmd.append("--no-plots")
    if no_vtk:
        cmd.append("--no-vtk")
    cmd += [str(a) for a in extra_args]
    full_env = dict(os.environ)
    if env:
        full_env.update({str(k): str(v) for k, v in env.items()})

    # Quiet: output captured (stderr goes into the error). Not quiet: the
    # command writes to this process's terminal, progress bar included (it
    # hides itself on a pipe), and the error points there.
    pipe = subprocess.PIPE if quiet else None
    proc = subprocess.Popen(cmd, stdout=pipe, stderr=pipe, env=full_env)
    try:
        _, err_bytes = proc.communicate(timeout=timeout)
    except KeyboardInterrupt:
        # The command got the same SIGINT: it finishes its step, writes its
        # checkpoint and exits 130. Let it, then pass the interrupt on.
        try:
            proc.wait(timeout=60)
        except BaseException:
            proc.kill()
        raise
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    code = proc.returncode
    if code != 0:
        err = (err_bytes or b"").decode("utf-8", "replace").strip()
        if not quiet:
            err = f"nspfem run exited with status {code} (its messages are above)"
        raise RunError(err or f"nspfem run exited with status {code}", code, cmd)
    summary = out_dir / "summary.json"
    try:
        with open(summary, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise RunError(f"nspfem run succeeded but {summary} could not be read: {e}", code, cmd) from e
