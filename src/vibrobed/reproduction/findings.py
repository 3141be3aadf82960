"""The findings summary at the top of the report: a few plain sentences, each with its number, generated from
the same verdicts and sweeps as the rest of the report (what was reproduced, what was not, what was found
beyond the paper). A sentence whose data is missing is left out.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from vibrobed.analysis.stats import stat_of
from vibrobed.reproduction.rules import AMBIGUOUS, INTERMEDIATE, NOT_REPRODUCED, REPRODUCED
from vibrobed.reproduction.verdict import J2, PAPER_J, Verdict, ju_text

RAMP_DIR = "ramp"  # out/ramp/hysteresis_tc_<t_c>.json, written by `vibrobed ramp`


def _final(verdicts: list[Verdict], record: dict | None) -> dict[int, str]:
    claims = (record or {}).get("claims", {})
    out = {}
    for v in verdicts:
        st = claims.get(str(v.claim))
        verdict = st["verdict"] if st else v.verdict
        out[v.claim] = "undecided" if verdict == AMBIGUOUS and st else verdict
    return out


def _tally(final: dict[int, str]) -> str:
    groups: dict[str, list[int]] = {}
    for c, v in final.items():
        groups.setdefault(v, []).append(c)
    order = [REPRODUCED, INTERMEDIATE, NOT_REPRODUCED, "undecided", AMBIGUOUS]
    bits = [f"{len(groups[k])} {k} ({', '.join(map(str, groups[k]))})" for k in order if k in groups]
    return (f"Of the paper's six claims, judged on the unbiased convection strength Ĵ² (J_u in J's units) over "
            f"seeds: {'; '.join(bits)}.")


def sentences(out: Path, verdicts: list[Verdict], record: dict | None = None) -> list[str]:
    """The findings, in order: the tally, then claim by claim where the data allows, then beyond the paper."""
    v = {x.claim: x for x in verdicts}
    final = _final(verdicts, record)
    s = [_tally(final)]
    on = v[2].data.get("onsets") if 2 in v else None
    if on:
        tcs = sorted(on, reverse=True)
        big = [f"{on[t].text()} at t_c = {t:g} cs" for t in tcs if t >= 0.1]
        line = f"Convection starts at α_c = {', '.join(big)} (the paper: \"around unity\")"
        if tcs[-1] < 0.1:
            line += f", and at α_c = {on[tcs[-1]].text()} at t_c = {tcs[-1]:g} cs (the paper: above 2)"
        s.append(f"{line}; claim 2 is {final[2]}.")
    d3 = v[3].data if 3 in v else {}
    if "ends" in d3 and d3.get("var") == J2:
        lo, hi = d3["ends"]
        s.append(f"At α = 2 convection weakens as t_c falls: J_u = {ju_text(hi)} at t_c = {d3['tcs'][-1]:g} cs against "
                 f"{ju_text(lo)} at {d3['tcs'][0]:g} cs (Spearman ρ = {d3['rho']:.2f}; claim 3 is {final[3]}).")
    d5 = v[5].data if 5 in v else {}
    if math.isfinite(d5.get("t_sigma", math.nan)) and math.isfinite(d5.get("t_J", math.nan)):
        sm = d5["sigma_smallest"]
        s.append(f"The detachment ratio σ drops below 1 at t_σ = {d5['t_sigma']:.3g} cs and J_u rises most steeply at "
                 f"t_J = {d5['t_J']:.3g} cs ({d5['gap']:.2f} grid steps apart), while σ = {sm.text()} at "
                 f"t_c = {d5['tcs'][0]:g} cs (claim 5 is {final[5]}).")
    counts = v[4].data.get("counts") if 4 in v else None
    if counts:
        mid = sorted(counts, reverse=True)[1] if len(counts) >= 3 else None
        if mid is not None:
            c = counts[mid]["lower"]
            n = sum(c.values())
            s.append(f"At t_c = {mid:g} cs the lower half of the bed is still in {c['still']} of {n} seeds and convects in "
                     f"{c['convects']} (partly mobile in {c['partly']}): the paper's one picture is one of several "
                     f"states there (claim 4 is {final[4]}).")
    s += _floor_sentence(out)
    s += _ramp_sentence(out)
    return s


def _floor_sentence(out: Path) -> list[str]:
    """The paper's J against J_u where the bed has no mean flow (the smallest t_c of Fig. 4, α = 2)."""
    from vibrobed.analysis.sweeps import sweep_or_none

    ds = sweep_or_none(out, "fig4")
    if ds is None or J2 not in ds or "contact_time" not in ds.dims:
        return []
    tc = min(ds["contact_time"].values.tolist())
    j2 = stat_of(ds[J2].sel(contact_time=tc).values)
    pj = stat_of(ds[PAPER_J].sel(contact_time=tc).values)
    if not (math.isfinite(j2.mean) and math.isfinite(pj.mean)):
        return []
    if abs(j2.mean) <= 2 * j2.se:
        return [f"Beyond the paper: at t_c = {tc:g} cs and α = 2 the bed has no mean flow (Ĵ² = {j2.text()}, within 2 "
                f"s.e. of 0), while the paper's J = {pj.text()} there is its noise floor."]
    if j2.mean < 0:
        return [f"Beyond the paper: at t_c = {tc:g} cs and α = 2 the bed has no mean flow: Ĵ² = {j2.text()} is below 0, "
                f"the signature of grains that only rattle in place (one block's flux is undone in the next), while the "
                f"paper's J = {pj.text()} there is its noise floor."]
    return [f"Beyond the paper: at t_c = {tc:g} cs and α = 2 the mean flow is J_u = {ju_text(j2)} against the paper's "
            f"J = {pj.text()}, whose noise floor is the rest."]


def _ramp_sentence(out: Path) -> list[str]:
    """The onset hysteresis of `vibrobed ramp`, from out/ramp (when it was run there)."""
    files = sorted((out / RAMP_DIR).glob("hysteresis_tc_*.json")) if (out / RAMP_DIR).is_dir() else []
    bits, none = [], True
    for f in sorted(files, key=lambda p: -float(p.stem.split("_")[-1])):
        h = json.loads(f.read_text())
        tc = f.stem.split("_")[-1]
        if h.get("onset_up") is None or h.get("onset_down") is None:
            bits.append(f"no convection at t_c = {tc} cs ({h.get('seeds', '?')} seeds)")
            continue
        none = none and not h.get("hysteretic", False)
        bits.append(f"at t_c = {tc} cs α rising gives the onset {h['onset_up']:.3g} and falling "
                    f"{h['onset_down']:.3g} ({h.get('seeds', '?')} seeds)")
    if not bits:
        return []
    head = "no hysteresis resolved: " if none else "hysteresis at some t_c: "
    return [f"Beyond the paper, ramping α up and down through the onset ({RAMP_DIR}/) shows {head}{'; '.join(bits)}."]
