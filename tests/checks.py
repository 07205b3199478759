"""The test scripts' one way to count checks and report them: each check
prints FAILED and what when it fails; finish() prints the closing line
'N passed, N failed' (which CI reads) and exits 1 if any check failed."""
import sys

passed = failed = 0


def check(ok, what, detail=""):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print("FAILED:", what)
        if detail:
            print(detail)


def finish():
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)
