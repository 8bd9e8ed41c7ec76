"""tools/mutate_guards.py over the guards of what synth reads back and of its bounded waits.

The modules below (checkpoints, sweep tables, the certificates folder, certify's size guards, the
MJCF guards, the scheduler probe) are added to :data:`mutate_guards.GUARDS` with their guard
lines and tests, then the tool runs as usual (same flags):

    nice -n 10 .venv/bin/python tools/mutate_readback.py --module distributed/checkpoint --jobs 2
    .venv/bin/python tools/mutate_readback.py --module mjcf_limits --list
"""
import sys
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import mutate_guards as mg
from mutate_guards import Module, G

RB = "tests/test_readback.py"
BD = "tests/test_bounded.py"
mg.GUARDS = mg.GUARDS + (
    Module("synth/distributed/checkpoint.py", (
        G("whole_number", "a value read back is a whole number in range, never converted"),
        G("digest_matches", "a record is used only when its integrity digest matches"),
        G("valid_run_key", "a header's run key has the form synth writes"),
        G("ClassificationCheckpoint._check_record", "a classification record is well formed and in sequence"),
    ), (f"{RB}::-k not sweep and not count and not certificates and not slow and not truncated",)),
    Module("synth/distributed/classify.py", (
        G("recheck_resumed", "classes read back are canonical, in their prefix, and their orbit sizes re-derived",
          "if ", "size =", "sizes.append", "verify_classes"),
    ), (f"{RB}::-k not sweep and not count and not certificates and not truncated",)),
    Module("synth/distributed/extension_count.py", (
        G("_Checkpoint.open", "a count read back is digest-checked and within its bounds",
          "if not", "whole_number", "if s %", "if c >", "free =", "most_fixed", "g = gcd"),
        G("count_by_extension", "resumed counts are checked against the total and Burnside",
          "big =", "if big", "if any(resumed)"),
    ), (f"{RB}::-k count",)),
    Module("synth/distributed/sweep.py", (
        G("_outcome_problem", "a table row read back has cells of synth's types"),
        G("recheck_read_row", "a row read back is 'checked yes' only when its design re-verifies"),
    ), (f"{RB}::-k sweep",)),
    Module("synth/atlas/atlas.py", (
        G("own_certificate", "a --certificates folder holds only this problem's certificates"),
        G("_check_dir", "a folder with other files is refused", "why", "if not p.exists", "create"),
    ), (f"{RB}::-k certificates",)),
    Module("synth/cli/certify.py", (
        G("_number", "matrix entries are read with the length and exponent guard"),
        G("_minors_at_most", "the minors bound is C(m, n)"),
        G("check_certificate", "sizes are bounded before any work", "minors is None", "if f > m - n"),
    ), (f"{BD}::-k certify",)),
    Module("synth/models/mjcf_limits.py", (
        G("_regular", "referenced files are regular and bounded"),
        G("_Walk.walk", "declared sizes are bounded", "> MAX_", "_regular(", "_png_size", "wh[0] * wh[1]"),
        G("_Walk.include", "includes are bounded", "MAX_INCLUDE", "_regular("),
        G("_png_size", "a PNG's size is read from its header"),
    ), (f"{BD}::-k mjcf or include or mesh or png or nested or huge_sizes or regular_include",)),
    Module("synth/distributed/engine.py", (
        G("probe_scheduler", "an address answers like Dask within the deadline, or is refused",
          "if not 8 <=", "rest_sizes", "pickle-protocol", "if t <= 0", "if not chunk"),
    ), (f"{BD}::-k probe",)),
)
sys.exit(mg.main(sys.argv[1:]))
