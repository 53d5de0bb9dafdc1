#!/usr/bin/python3
"""Counts gtest/rostest results (JUnit XML) under folders; prints 'N passed, N failed'.

Exit status 0 only when at least one test ran and none failed. catkin writes a MISSING-*.xml
failure for a test binary that produced no result (a crash), so those count as failures."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main(folders):
    passed, failed, skipped, failures = 0, 0, 0, []
    paths = []
    for folder in folders:
        paths += sorted(glob.glob(os.path.join(folder, "**", "*.xml"), recursive=True))
    for path in paths:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            failed += 1
            failures.append("%s: unreadable result file (%s)" % (path, e))
            continue
        cases = root.iter("testcase")
        for case in cases:
            name = "%s.%s" % (case.get("classname", "?"), case.get("name", "?"))
            bad = case.find("failure")
            if bad is None:
                bad = case.find("error")
            if bad is not None:
                failed += 1
                # The assertion's own text (file:line and the values), so a CI log says why.
                text = bad.get("message") or bad.text or ""
                lines = [l for l in text.strip().splitlines() if l.strip()][:12]
                failures.append("%s (%s)%s" % (name, os.path.basename(path),
                                               "".join("\n    " + l for l in lines)))
            elif case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    for f in failures:
        print("FAILED: " + f)
    if skipped:
        print("%d skipped" % skipped)
    # The last line, exactly "N passed, N failed", is what CI reads.
    print("%d passed, %d failed" % (passed, failed), flush=True)
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:] or ["."]))
