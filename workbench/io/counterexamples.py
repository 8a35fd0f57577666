"""A campaign's shrunk counterexample as files that ``workbench certify`` / ``verify`` / ``simulate`` replay:
system.toml, input.toml (pieces), observer.cert.json, REPLAY.md (the command lines)."""
from __future__ import annotations

from pathlib import Path

from certificates import exact

from ..model.mappings import spec_of

__all__ = ["write_counterexample", "mapping_toml", "matrices_toml"]


def _toml_value(v) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v))


def mapping_toml(spec: dict) -> list[str]:
    """TOML lines of a ``[mapping]`` table (:func:`workbench.model.mappings.spec_of`); floats as their repr,
    which the system reader takes as that exact decimal.

    Parameters
    ----------
    spec : dict
        The table.

    Returns
    -------
    list of str
    """
    if "component" in spec:
        out = []
        for comp in spec["component"]:
            out.append("[[mapping.component]]")
            out += [f"{k} = {_toml_value(v)}" for k, v in comp.items()]
        return out
    return ["[mapping]"] + [f"{k} = {_toml_value(v)}" for k, v in spec.items()]


def matrices_toml(system) -> list[str]:
    """TOML lines of a system file's ``[matrices]`` table: every matrix as exact text (``p/q`` strings), F as a
    vector, D when the system has one.

    Parameters
    ----------
    system : workbench.model.systems.System
        The system.

    Returns
    -------
    list of str
    """
    lines = ["[matrices]"]
    for key in ("A", "B", "C", "G", "H", "E"):
        lines.append(f"{key} = {_toml_matrix(getattr(system, key))}")
    lines.append("F = [" + ", ".join(f'"{r[0]}"' for r in exact.text_rows(system.F)) + "]")
    if system.D is not None:
        lines.append(f"D = {_toml_matrix(system.D)}")
    return lines


def _toml_matrix(m) -> str:
    return "[" + ", ".join("[" + ", ".join(f'"{x}"' for x in row) + "]" for row in exact.text_rows(m)) + "]"


def write_counterexample(inst, out: Path) -> dict:
    """Write the files of a shrunk counterexample.

    Parameters
    ----------
    inst : theorems.instances.ObserverInstance
        The instance (system, map, input, states, step, and ``certificate_of_run()``).
    out : pathlib.Path
        The folder (created).

    Returns
    -------
    dict
        The folder and the replay command lines.
    """
    """The shrunk counterexample as files ``workbench certify`` / ``simulate`` replay:
    system.toml, input.toml (pieces), observer.cert.json, and the command lines."""
    out.mkdir(parents=True, exist_ok=True)
    s = inst.system
    lines = [f'name = "counterexample ({inst.broken or "no hypothesis broken"})"', f'form = "{s.form}"', ""]
    lines += matrices_toml(s)
    lines += ["", "[initial]", "x0 = [" + ", ".join(repr(float(v)) for v in inst.x0) + "]",
              "xhat0 = [" + ", ".join(repr(float(v)) for v in inst.xhat0) + "]"]
    if inst.rho is None:                       # the system's own map (a polyhedral normal cone)
        lines += ["", "# the map of the campaign: the system's own"]
        spec = dict(s.mapping)
    else:
        lines += ["", "# the map of the campaign (per component): " + ", ".join(g.name for g in inst.rho.graphs)]
        spec = spec_of(inst.rho)
    if s.form == "lure":
        if spec is None:
            lines.append("# (a negative control's map: not expressible as a [mapping] table)")
        else:
            lines += mapping_toml(spec)
    (out / "system.toml").write_text("\n".join(lines) + "\n")
    pieces = []
    if hasattr(inst.u, "channels"):          # a sine input: one [[channel]] per input channel
        for a, w, ph in inst.u.channels:
            pieces += ["[[channel]]", 'kind = "sine"', f'amplitude = "{a}"', f'omega = "{w}"', f'phase = "{ph}"', ""]
    else:
        for p in inst.u.pieces:
            pieces += ["[[piece]]", f'start = "{p.start}"', "value = [" + ", ".join(f'"{v}"' for v in p.value) + "]",
                       "slope = [" + ", ".join(f'"{v}"' for v in p.slope) + "]", ""]
    (out / "input.toml").write_text("\n".join(pieces))
    cert = inst.certificate_of_run()        # of the gains the campaign ran (a negative control's: refuted)
    cert.save(out / "observer.cert.json")
    th = getattr(inst, "theta", 1)
    theta = f" --theta {th}" if th != 1 else ""
    cmds = {"certify": f"workbench certify {out / 'system.toml'} --design "
                       f"{'observer-extended' if inst.extended else 'observer-basic'}",
            "verify": f"workbench verify {out / 'observer.cert.json'}",
            "simulate": f"workbench simulate {out / 'system.toml'} --input {out / 'input.toml'} --t-end {inst.t_end} "
                        f"--h {inst.h}{theta} --observer {out / 'observer.cert.json'} -o {out / 'trajectory.csv'}"}
    (out / "REPLAY.md").write_text("# Replay\n\n" + "\n".join(f"    {c}" for c in cmds.values()) + "\n")
    return {"dir": str(out), **cmds}
