"""``synth patterns``: enumerate and classify minor-sign patterns."""
from __future__ import annotations

import sys

from synth.cli.common import (
    DEFAULT_TIME_LIMIT,
    add_topology_args,
    sizes_from_topology,
    topology_of,
    command_time_limit,
    guard_patterns,
    nonneg_int,
    print_json,
    time_limit_arg,
    whole_number,
)
from synth.criteria.exact import format_exact_criterion
from synth.criteria.generate import format_paper_criterion
from synth.errors import InputError
from synth.problem.spec import ProblemSpec
from synth.search.enumerate import enumerate_patterns, parse_drop
from synth.signs.combinatorics import label


#: From this many tendons (up to the orbit method's 9) ``synth patterns --criterion exact`` runs the
#: prefix tasks in-process by default (``--method orbits``: the single orbit search).
SPLIT_MIN_TENDONS = 8
SPLIT_MAX_TENDONS = 9


def register(sub) -> None:
    p = sub.add_parser("patterns", help="enumerate fault-tolerant minor-sign patterns (paper or exact criterion)",
                       description="Enumerate every minor-sign pattern a criterion accepts, count them and "
                                   "classify them up to tendon renumbering and global sign.")
    p.add_argument("--dof", type=whole_number("--dof"), default=None, help="joints n (or from --topology/--routing)")
    p.add_argument("--tendons", type=whole_number("--tendons"), default=None,
                   help="tendons m (or from --topology/--routing)")
    p.add_argument("--faults", type=whole_number("--faults"), default=1, help="tendon failures to tolerate (default 1)")
    p.add_argument("--criterion", choices=["paper", "exact"], default="paper",
                   help="paper: the generated rational-basis criterion (sufficient); exact: chirotope + "
                        "hyperplane counts (necessary and sufficient)")
    p.add_argument("--drop", default="", help='minors the paper criterion disregards, e.g. "127,146,237,247,345"')
    p.add_argument("--backend", choices=["auto", "z3", "sat"], default="auto", help="solver (auto = sat)")
    p.add_argument("--method", choices=["auto", "plain", "orbits"], default="auto",
                   help="plain: one solver call per labelled pattern; orbits: one per class (exact criterion); "
                        "auto: orbits, from 8 tendons on split into prefix tasks run in this process")
    p.add_argument("--limit", type=nonneg_int("--limit"), default=None,
                   help="stop after this many labelled patterns (complete: false)")
    p.add_argument("--time-limit", type=time_limit_arg(), default=None,
                   help=f"seconds (default {DEFAULT_TIME_LIMIT:g}; 0: no limit); return what was found with complete: false")
    p.add_argument("--progress", action="store_true", help="progress on stderr (default: when stderr is a terminal)")
    p.add_argument("--print-criterion", action="store_true", help="print the generated criterion first")
    p.add_argument("--show", type=nonneg_int("--show"), default=4,
                   help="representatives to print in text mode (default 4)")
    p.add_argument("--compare-paper", action="store_true",
                   help="exact criterion: count the patterns the paper's criterion also accepts, and ask z3 "
                        "whether any chirotope passes the paper's test without being fault tolerant")
    p.add_argument("--realise", action="store_true",
                   help="exact criterion: decide every class — an exact realising matrix, a certificate that no "
                        "matrix exists, or undecided (the realisability atlas, docs/atlas.md)")
    p.add_argument("--certificates", metavar="DIR", default=None,
                   help="with --realise: write each class's matrix or certificate to DIR/class-NNNNN.json "
                        "(re-check with 'synth certify FILE')")
    p.add_argument("--workers", type=nonneg_int("--workers"), default=None, metavar="N",
                   help="exact criterion: split the classification into prefix tasks run on a local Dask "
                        "cluster of N worker processes (docs/distributed.md)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="exact criterion: run the prefix tasks on a running Dask cluster (tcp://host:8786)")
    p.add_argument("--resume", default=None, metavar="FILE",
                   help="exact criterion: checkpoint each finished prefix task to FILE (JSON lines) and skip "
                        "the tasks it already holds")
    p.add_argument("--split-bits", type=nonneg_int("--split-bits"), default=None, metavar="K",
                   help="key bits fixed per prefix task (default: automatic)")
    p.add_argument("--count-only", action="store_true",
                   help="exact criterion: count the labelled patterns without listing the classes — the sum over "
                        "the classes of (dof, tendons-1, faults-1) of orbit size x fault-tolerant extensions; "
                        "reaches sizes with too many classes to list, e.g. 4 x 9 (with --workers/--scheduler "
                        "on Dask; docs/distributed.md)")
    p.add_argument("--count-by", choices=("deletion", "contraction"), default=None,
                   help="--count-only: split by deleting the last tendon (default; extensions of the "
                        "(dof, tendons-1, faults-1) classes) or by contracting it (liftings of the "
                        "(dof-1, tendons-1, faults) classes: a second, different split of the same count; "
                        "also counts --faults 0)")
    add_topology_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run, soft_interrupt=True)    # Ctrl-C: the partial result, exit 130


def _pattern_text(p: dict, m: int) -> str:
    return " ".join(f"D{label(S, m)}{'>' if s > 0 else '<'}0" for S, s in p.items())


def _named(r) -> dict[str, str]:
    """Which of the paper's printed patterns (and negations) are among the listed patterns."""
    from synth.criteria.named import NAMED_PATTERNS
    out = {}
    for name, (pn, pm, pat) in NAMED_PATTERNS.items():
        if (pn, pm) != (r.dof, r.tendons) or not set(pat) <= set(r.variables):
            continue
        if r.criterion == "exact":   # the listed patterns may be a sample: ask the solver
            from synth.search.enumerate import exact_extension_exists
            hit = lambda s: exact_extension_exists(r.dof, r.tendons, r.faults,  # noqa: E731
                                                   {S: s * v for S, v in pat.items()})
        else:
            hit = lambda s: any(all(p.get(S) == s * v for S, v in pat.items()) for p in r.patterns)  # noqa: E731
        out[name] = {(True, True): "found, and its negation" if r.criterion == "paper" or r.complete
                     else "extends to accepted patterns, and its negation", (True, False): "found (negation not)",
                     (False, True): "only its negation found", (False, False): "not found"}[(hit(1), hit(-1))]
    return out


def _count_only(args, spec, progress) -> int:
    """``--count-only``: the labelled count by extension (synth.distributed.extension_count)."""
    n, m, f = spec.n, spec.m, spec.faults
    if args.criterion != "exact":
        raise InputError("--count-only: counts exact-criterion patterns; add --criterion exact")
    clash = [flag for flag, on in (("--realise", args.realise), ("--certificates", args.certificates is not None),
                                   ("--limit", args.limit is not None), ("--drop", bool(args.drop)),
                                   ("--split-bits", args.split_bits is not None),
                                   ("--compare-paper", args.compare_paper), ("--method", args.method != "auto"),
                                   ("--print-criterion", args.print_criterion)) if on]
    if clash:
        raise InputError(f"--count-only: lists no classes, so it takes no {clash[0]}; drop one of the two")
    from synth.distributed.extension_count import count_by_extension
    r = count_by_extension(n, m, f, workers=args.workers, scheduler=args.scheduler, time_limit=spec.time_limit,
                           progress=progress, resume=args.resume, by=args.count_by or "deletion")
    pn, pm, pf = r.parent_size
    how = (f"extension count: every pattern is one of the {r.parent_classes:,} classes of ({pn}, {pm}, {pf}) "
           f"({r.parent_count:,} patterns, {r.parent_seconds:.1f} s) plus the signs of the minors with tendon {m}"
           if r.by == "deletion" else
           f"lifting count: every pattern's contraction by tendon {m} is one of the {r.parent_classes:,} classes "
           f"of ({pn}, {pm}, {pf}) ({r.parent_count:,} patterns, {r.parent_seconds:.1f} s); plus the signs of "
           f"the minors without tendon {m}")
    from synth.cli.main import INTERRUPTED
    stopped = "interrupt" if INTERRUPTED and not r.complete else r.stopped_by
    if args.json:
        j = r.to_json()
        j["stopped_by"] = stopped
        print_json(j)
        return 0
    cls = f", {r.classes:,} classes up to symmetry" if r.classes is not None else ""
    if r.complete:
        print(f"{r.count} patterns{cls} — complete")
    elif r.parents_done == 0:
        done = "extended" if r.by == "deletion" else "lifted"
        print(f"no patterns counted — INCOMPLETE (stopped by {stopped} before any parent was {done})")
    else:
        print(f"{r.count} patterns of {r.parents_done:,} of the {r.parent_classes:,} parent classes — "
              f"INCOMPLETE (stopped by {stopped})")
    sym = [f"{'·'.join(map(str, ct))}{'+' if sg > 0 else '−'}: {fix:,}" for ct, sg, _, fix in r.fixed if fix]
    rows = [("criterion", "exact (uniform chirotopes, hyperplane counts)"),
            ("size", f"{n} joints, {m} tendons, {f} fault(s)"),
            ("method", how if r.parents_complete else
                       f"{how.split(':')[0]}: the classification of the parents ({pn}, {pm}, {pf}) stopped "
                       f"at {r.parent_classes:,} classes after {r.parent_seconds:.1f} s (incomplete)"),
            ("parents done", f"{r.parents_done:,} of {r.parent_classes:,} classes, {r.tasks[0]} of {r.tasks[1]} "
                             f"tasks, {r.where}, {r.elapsed:.1f} s")]
    if r.classes is not None:
        rows.append(("classes", f"{r.classes:,} by Burnside's lemma: (patterns + Σ over the {len(r.fixed)} "
                                f"conjugacy classes of g ≠ 1 of size × fixed patterns) / 2·{m}!, an exact "
                                "division; not listed"))
        rows.append(("symmetric", "patterns fixed by a renumbering (cycle type, sign): "
                                  + ("; ".join(sym) if sym else "none")))
    else:
        rows.append(("classes", f"at least {r.classes_lower_bound:,} (patterns / 2·{m}!); not counted "
                                "(incomplete)" if r.complete else "not counted (incomplete)"))
    if any(r.resumed):
        rows.append(("resumed", f"{r.resumed[0]} chunk count(s) and {r.resumed[1]} fixed-point count(s) from "
                                f"{args.resume}: integrity digests and bounds checked, the counts themselves "
                                "NOT recounted"))
    w = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}")
    return 0


def run(args) -> int:
    topology = topology_of(args.topology)
    dof, tendons = sizes_from_topology(args, topology)
    spec = ProblemSpec(dof, tendons, faults=args.faults, time_limit=command_time_limit(args.time_limit),
                       routing=args.routing, topology=topology)
    n, m, f = spec.n, spec.m, spec.faults
    progress = args.progress or (sys.stderr.isatty() and not args.json)
    from synth.search.encoding import masked
    if masked(spec):
        return run_masked(args, spec, topology, progress)
    if args.count_by is not None and not args.count_only:
        raise InputError("--count-by: chooses the split of --count-only; add --count-only or drop --count-by")
    if args.count_only:     # sized by its parents (m − 1 tendons): guarded in count_by_extension
        return _count_only(args, spec, progress)
    guard_patterns(n, m, f, args.criterion)
    progress = args.progress or (sys.stderr.isatty() and not args.json)
    if args.print_criterion:
        drop = parse_drop(args.drop, n, m)
        text = (format_paper_criterion(n, m, f, drop=drop) if args.criterion == "paper"
                else format_exact_criterion(n, m, f))
        if args.json:
            sys.stderr.write(text + "\n")
        else:
            print(f"{args.criterion} criterion, {n} joints, {m} tendons, {f} fault(s):")
            print(text)
            print()
    if args.realise or args.certificates is not None:    # checked before the (long) classification
        from synth.atlas.atlas import check_request
        check_request(args.criterion, m, args.certificates, args.method, n=n, faults=f)
    split = None
    asked = args.workers is not None or args.scheduler or args.resume or args.split_bits is not None
    # the default from SPLIT_MIN_TENDONS tendons on: the same classes by prefix tasks run one after the
    # other in this process (synth.distributed.split) — each task's orbit searches visit only images
    # with its prefix, a third to 40 % of the single orbit search's CPU at (3, 9, 2) and (4, 8, 1);
    # --method orbits keeps the single search, --limit/--drop/--realise need it
    auto_split = (not asked and args.criterion == "exact" and args.method == "auto" and args.limit is None
                  and not args.drop and not args.realise and args.certificates is None
                  and SPLIT_MIN_TENDONS <= m <= SPLIT_MAX_TENDONS)
    if asked or auto_split:
        from synth.distributed.classify import check_split_request, classify   # prefix tasks (docs/distributed.md)
        check_split_request(args.criterion, args.method, args.limit, args.drop)
        split = classify(n, m, f, workers=args.workers, scheduler=args.scheduler, bits=args.split_bits,
                         backend=args.backend, time_limit=spec.time_limit, progress=progress, resume=args.resume)
        r = split.result
    streamed = None
    if split is None and (args.realise or args.certificates is not None):   # decide classes as they stream
        from synth.atlas.atlas import ClassDecider
        streamed = ClassDecider(n, m, f, certificates=args.certificates)   # the search shows progress
    if split is None:
        r = enumerate_patterns(spec, criterion=args.criterion, drop=args.drop, backend=args.backend,
                               limit=args.limit, progress=progress, method=args.method, on_class=streamed)
    atlas = None
    if args.realise or args.certificates is not None:   # the realisability atlas (synth.atlas)
        from synth.atlas import decide_classes
        left = None if spec.time_limit is None else max(spec.time_limit - r.elapsed, 1e-3)
        from synth.cli.main import INTERRUPTED
        if INTERRUPTED:         # Ctrl-C: report the classes decided so far, decide no more
            left = 1e-3
        atlas = decide_classes(r, time_limit=left, certificates=args.certificates, progress=progress,
                               streamed=streamed)
    from synth.cli.main import INTERRUPTED

    if INTERRUPTED and not r.complete:          # stopped by Ctrl-C, not by the clock
        import dataclasses

        r = dataclasses.replace(r, stopped_by="interrupt")
    cmp = None
    if args.compare_paper and not INTERRUPTED:
        if args.criterion != "exact":
            raise InputError("--compare-paper: compares the exact criterion with the paper's; add --criterion exact")
        from synth.search.enumerate import compare_with_paper
        left = None if spec.time_limit is None else max(spec.time_limit - r.elapsed, 1e-3)
        cmp = compare_with_paper(n, m, f, exact=r, time_limit=left)
    if args.json:
        j = r.to_json()
        if cmp is not None:
            j["paper_comparison"] = cmp.to_json()
        if atlas is not None:
            j.update(atlas.to_json())
        if split is not None:
            split.to_json(j)           # adds the "split" entry (the result's JSON is built once)
        print_json(j)
        return 0
    verdict = "complete" if r.complete else f"INCOMPLETE (stopped by {r.stopped_by})"
    cls = "classes not computed" if r.classes is None else \
        f"{r.classes} class{'' if r.classes == 1 else 'es'} up to symmetry"
    print(f"{r.count} patterns, {cls} — {verdict}")
    rows = [
        ("criterion", f"{r.criterion}" + (" (uniform chirotopes, hyperplane counts)" if r.criterion == "exact"
                                          else " (generated rational-basis criterion)")),
        ("size", f"{n} joints, {m} tendons, {f} fault(s)"),
        ("variables", f"{len(r.variables)} minors" + (f" (dropped {', '.join('D' + label(S, m) for S in r.drop)})"
                                                     if r.drop else "")),
        ("symmetry", r.symmetry),
        ("solver", f"{r.backend}, {r.method}, {r.solver_calls} calls, {r.elapsed:.2f} s"),
    ]
    if split is not None:
        from synth.distributed.classify import split_row
        rows.append(split_row(split))
    if cmp is not None:
        sound = {False: "none (z3: unsat)", True: "SOME (z3: sat)", None: "unknown (time limit)"}
        rows.append(("paper's test", f"accepts {cmp.paper_count} of these {cmp.exact_count}; "
                                     f"exact adds {cmp.exact_only}"
                                     + ("" if cmp.complete else " (the classes compared before the time limit)")))
        rows.append(("unsound cases", "chirotopes passing the paper's test but not fault tolerant: "
                                      + sound[cmp.paper_chirotope_not_tolerant]))
    if atlas is not None:
        from synth.atlas.text import atlas_rows
        rows += atlas_rows(atlas, args.certificates)
    named = _named(r)
    if named:
        rows.append(("paper's", "; ".join(f"{k} {v}" for k, v in named.items())))
    if not r.complete and r.criterion == "exact" and r.stopped_by == "time":
        from synth.signs.symmetry import MAX_TABULATED_TENDONS
        if m - 1 <= MAX_TABULATED_TENDONS and (f >= 1 or n >= 3):   # count_by_extension's preconditions
            how = "" if f >= 1 else " --count-by contraction"
            rows.append(("totals", f"too many to list in the time? 'synth patterns --dof {n} --tendons {m} "
                                   f"--faults {f} --criterion exact --count-only{how}' counts every pattern and "
                                   "class exactly without listing them"))
    w = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}")
    if r.representatives and args.show:
        shown = r.representatives[:args.show]
        print(f"representatives ({len(shown)} of {r.classes}; class size in brackets):")
        for i, p in enumerate(shown):
            real = f" ({atlas.entries[i].realisation})" if atlas is not None and i < len(atlas.entries) else ""
            print(f"  [{r.orbit_sizes[i]}]{real} {_pattern_text(p, m)}")
    return 0


def run_masked(args, spec, topology, progress) -> int:
    """A routing mask with zeros: the generic patterns of the mask (structural zeros fixed at 0),
    enumerated plainly, classes under the renumberings that keep the mask, realised under it on
    ``--realise`` (no atlas certificates, no prefix split, no count by extension)."""
    from math import comb
    n, m, f = spec.n, spec.m, spec.faults
    clash = [flag for flag, on in (("--count-only", args.count_only), ("--workers", args.workers is not None),
                                   ("--scheduler", bool(args.scheduler)), ("--resume", bool(args.resume)),
                                   ("--split-bits", args.split_bits is not None),
                                   ("--certificates", args.certificates is not None),
                                   ("--compare-paper", args.compare_paper), ("--drop", bool(args.drop))) if on]
    if clash:
        raise InputError(f"{clash[0]}: not available with a routing mask's structural zeros (the masked "
                         "enumeration is plain, in this process); drop it")
    if args.criterion != "exact":
        raise InputError("--criterion: the paper's criterion assumes every minor nonzero; a routing mask with 0 "
                         "entries fixes some minors at 0: add --criterion exact")
    guard_patterns(n, m, f, "exact")
    if args.print_criterion:
        from synth.signs.structural import structural_zeros
        z = structural_zeros(spec.mask)
        text = (f"structural zeros: {int(z.sum())} of {len(z)} minors (no perfect matching on the mask)\n"
                + format_exact_criterion(n, m, f))
        sys.stderr.write(text + "\n") if args.json else print(text + "\n")
    r = enumerate_patterns(spec, criterion="exact", backend=args.backend, limit=args.limit, progress=progress,
                           method="plain" if args.method == "auto" else args.method)
    realised = []
    if args.realise:
        from synth.realise import realise
        from synth.verify.checks import verify_fault_tolerance
        for k, p in enumerate(r.representatives):
            rr = realise(p, spec, objective="margin", starts=4)
            ok = rr.ok and verify_fault_tolerance([list(row) for row in rr.matrix], f).ok
            realised.append((k, ok, rr.matrix if ok else None))
    names = topology.joint_names if topology is not None else ()
    if args.json:
        j = r.to_json()
        from synth.signs.combinatorics import minor_index
        mi = minor_index(n, m)
        live = set(r.variables)
        j["structural_zeros"] = [label(S, m) for S in map(tuple, mi.sets.tolist()) if S not in live]
        if topology is not None:
            j["topology"] = topology.to_table()
        if args.realise:
            j["realised"] = [{"class": k + 1, "realised": ok,
                              "matrix": None if M is None else [[str(v) for v in row] for row in M]}
                             for k, ok, M in realised]
        print_json(j)
        return 0
    verdict = "complete" if r.complete else f"INCOMPLETE (stopped by {r.stopped_by})"
    print(f"{r.count} patterns, {r.classes} class{'' if r.classes == 1 else 'es'} up to symmetry — {verdict}")
    rows = [("criterion", "exact on the mask's generic patterns (structural zeros fixed at 0, Grassmann–Plücker "
                          "relations with zero terms, hyperplane counts)"),
            ("size", f"{n} joints, {m} tendons, {f} fault(s)"),
            ("routing", spec.routing),
            ("variables", f"{len(r.variables)} of the {comb(m, n)} minors; the other {comb(m, n) - len(r.variables)} "
                          "are structural zeros"),
            ("symmetry", r.symmetry),
            ("solver", f"{r.backend}, plain, {r.solver_calls} calls, {r.elapsed:.2f} s")]
    if topology is not None:
        rows.insert(2, ("topology", topology.describe().replace("\n", ";")))
    if args.realise:
        good = sum(ok for _, ok, _ in realised)
        rows.append(("realised", f"{good} of {len(realised)} classes by a matrix with the mask, checked exactly"
                                 + ("" if good == len(realised) else " (the others not found: says nothing about "
                                                                      "existence)")))
    w = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{w}}  {v}")
    if r.representatives and args.show:
        shown = r.representatives[:args.show]
        print(f"representatives ({len(shown)} of {r.classes}; class size in brackets; other minors 0):")
        for k, p in enumerate(shown):
            print(f"  [{r.orbit_sizes[k]}] " + _pattern_text(p, m))
    if realised and args.show:
        from synth.signs.exact import fmt
        for k, ok, M in realised[:args.show]:
            if M is not None:
                print(f"class {k + 1}: realised by")
                nw = max((len(s) for s in names), default=0)
                for i, row in enumerate(M):
                    print("  " + (f"{names[i]:<{nw}}  " if names else "") + "[" + "  ".join(fmt(v) for v in row) + "]")
    return 0
