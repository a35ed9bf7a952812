#!/usr/bin/env python3
"""Checks the tree's architecture rules (issue 20's acceptance); python3 stdlib only.

  1. No tracked C++ source file (.cc, .h) is longer than MAX_LINES lines.
  2. No struct or class in include/ declares more than MAX_FIELDS data members
     (non-static members; `int a, b;` counts two; nested types are counted on their own).
  3. No comment in include/ reports a measurement. A heuristic, per comment line: a number
     with a unit of a result (mm, %, ms, us, s, frames/s, fps, px, pixels, hyp/s, KB, MB),
     "fell/rose from N", "we measured", "X -> Y mm", "X against Y", "as before", a seed
     ("seed 1"), a count of runs ("36 runs") or a list of figures ("68.9 / 73.3 / 75.4").
     Contracts pass: a unit without a number ("in mm"), an interval ("[0, 1]", "(0, 500] mm"),
     a tolerance ("+-15 %"), a value tied to its option or bound ("= 10 px", "default 2 px",
     "at most 5 %", "less than 100 mm", "every 50 ms", "at 30 fps", "by 2 pixels").

Every violation is printed as file:line: rule: text. Exit status 1 when there is one,
0 otherwise; `--report` prints the same list and exits 0.

  python3 scripts/check_architecture.py [--report] [--root DIR]
  python3 scripts/check_architecture.py --self-test   # the heuristics on fixed examples
"""

import argparse
import os
import re
import subprocess
import sys

MAX_LINES = 600
MAX_FIELDS = 30

# --- rule 3: measurements in comments -------------------------------------------------

NUMBER = r"(?:\+-|±|[-+])?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?"
UNIT = (r"(?:mm/s\^2|mm/s|mm|%|ms|us|µs|frames/s|frames per second|fps|px|pixels?|hyp/s|"
        r"hypotheses/s|KB|MB|GB|s)")
# A number directly followed by one of the units above (a unit that ends in a letter must
# end the word: "10 mm" and "10 mm/s" match, "3 mmode" does not).
NUMBER_UNIT = re.compile(r"(?<![\w.])(?<!\d,)(?:" + NUMBER + r"\s*-\s*)?(" + NUMBER + r")\+?\s*" + UNIT +
                         r"(?![\w^])")
# One significant digit ("1", "30", "0.5", "100"): how a chosen bound or value reads. A figure
# read off a run rarely is ("68.9", "31", "370"); round values pass without a lead.
ROUND = re.compile(r"^[-+]?0*(?:\.0*)?[1-9]0*(?:\.0*)?$")
# What may stand right before a number in a contract: an option's value or bound.
CONTRACT_LEAD = re.compile(
    r"(?:=|<|>|<=|>=|≤|≥|\bdefaults?(?: to| is)?|\be\.g\.|\bi\.e\.|\bat most|\bat least|"
    r"\bup to|\bless than|\bmore than|\bbelow|\babove|\bwithin|\bevery|\bafter|\bplus|"
    r"\bminus|\btimes|\bper|\ban|\bat|\bby|/|x)\s*$",
    re.IGNORECASE)
NARRATIVE = [
    (re.compile(r"\b(?:fell|falls?|falling|rose|rises?|rising|dropped|drops?|grew|grows?|went|"
                r"improved|worsened)\s+from\s+[-+]?\d", re.I), "fell/rose from"),
    (re.compile(r"\bwe (?:measured|found|tried)\b", re.I), "we measured"),
    (re.compile(r"\b(?:gave|scored|measured)\s+(?:about\s+)?[-+]?\d", re.I),
     "gave N"),
    (re.compile(NUMBER + r"\s*" + UNIT + r"?\s*(?:->|→)\s*" + NUMBER + r"\s*" + UNIT +
                r"(?![\w^])"), "X -> Y"),
    (re.compile(NUMBER + r"\s*" + UNIT + r"\s*(?:->|→)\s*" + NUMBER), "X -> Y"),
    (re.compile(NUMBER + r"\s*" + UNIT + r"?\s+against\s+" + NUMBER), "X against Y"),
    (re.compile(r"\bas before\b", re.I), "as before"),
    (re.compile(r"\bseeds? \d"), "names the seed of a run"),
    (re.compile(r"\b\d+ (?:[\w']+ ){0,4}runs\b"), "counts runs"),
    (re.compile(NUMBER + r" / " + NUMBER + r" / " + NUMBER), "X / Y / Z figures"),
    (re.compile(r"\bfrom\s+" + NUMBER + r"\s*(?:mm|%|ms)?\s+to\s+" + NUMBER +
                r"\s*(?:mm|%|ms)\b"), "from X to Y"),
]
# An interval of two bounds is a range, not a result: "[0, 1]", "(0, 500] mm".
BRACKETED = re.compile(r"[\[(]\s*[-+]?[\w.]+\s*,\s*[-+]?[\w.]+\s*[\])]")


def comment_lines(text):
    """Yields (line number, comment text) for every // and /* */ comment line."""
    in_block = False
    for number, line in enumerate(text.splitlines(), 1):
        rest = line
        comment = []
        while rest:
            if in_block:
                end = rest.find("*/")
                if end < 0:
                    comment.append(rest)
                    rest = ""
                else:
                    comment.append(rest[:end])
                    rest = rest[end + 2:]
                    in_block = False
                continue
            # Skip string literals so that "//" inside one is not a comment.
            match = re.search(r'"(?:\\.|[^"\\])*"|//|/\*', rest)
            if not match:
                break
            if match.group(0) == "//":
                comment.append(rest[match.end():])
                break
            if match.group(0) == "/*":
                in_block = True
                rest = rest[match.end():]
                continue
            rest = rest[match.end():]
        if comment:
            yield number, " ".join(comment).strip()


def measurement_in(comment, before=""):
    """The reason a comment line reads as a reported measurement, or None. `before` is the
    comment line above it, read for what leads a number that starts this line."""
    for pattern, reason in NARRATIVE:
        if pattern.search(comment):
            return reason
    unbracketed = BRACKETED.sub(lambda m: " " * len(m.group(0)), comment)
    for match in NUMBER_UNIT.finditer(unbracketed):
        lead = (before + " " if before else "") + unbracketed[:match.start()]
        number = match.group(1)
        if number.startswith(("+-", "±")) or ROUND.match(number.replace(",", "")) or \
                CONTRACT_LEAD.search(lead):
            continue
        return "number with unit '%s'" % match.group(0).strip()
    return None


# --- rule 2: data members of structs and classes ----------------------------------------

def strip_comments_and_strings(text):
    """The text with comments, string and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join("\n" if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * max(0, j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


TYPE_HEAD = re.compile(r"\b(struct|class)\s+(?:alignas\s*\([^)]*\)\s*)?(\w+)\s*(?:final\s*)?"
                       r"(?::[^;{()]*)?\{")
NOT_A_MEMBER = re.compile(
    r"^(?:using|typedef|friend|static|static_assert|template|enum|struct|class|union|"
    r"namespace|operator|virtual|explicit|constexpr\s+static)\b")
ACCESS = re.compile(r"^\s*(?:public|private|protected)\s*:")


def top_level(statement, chars):
    """Positions of the characters in `chars` outside (), [], {} and <>."""
    depth, positions = 0, []
    for i, c in enumerate(statement):
        if c in chars and depth == 0:
            positions.append(i)
        if c in "([{<":
            depth += 1
        elif c in ")]}>":
            depth = max(0, depth - 1)
    return positions


def members_in(statement):
    """How many data members a statement of a class body declares (0 for anything else)."""
    statement = " ".join(statement.split())
    while True:
        stripped = ACCESS.sub("", statement, count=1)
        if stripped == statement:
            break
        statement = stripped.strip()
    if not statement or NOT_A_MEMBER.match(statement):
        return 0
    if re.match(r"^(?:inline\s+)?(?:static\s+|constexpr\s+)+", statement):
        return 0
    # A function: a parameter list before any initializer.
    head = re.split(r"=|\{", statement, maxsplit=1)[0]
    if top_level(head, "("):
        return 0
    if "~" in head or re.search(r"\boperator\b", head):
        return 0
    return len(top_level(statement, ",")) + 1


def struct_fields(text):
    """Yields (line, name, data members) for every struct or class defined in the text."""
    code = strip_comments_and_strings(text)
    for head in TYPE_HEAD.finditer(code):
        before = code[max(0, head.start() - 12):head.start()]
        if re.search(r"\benum\s*$", before):
            continue
        i, n = head.end(), len(code)
        depth, statement, count = 0, [], 0
        pending_function = False
        while i < n:
            c = code[i]
            if c == "{":
                if depth == 0:
                    so_far = "".join(statement)
                    head_part = re.split(r"=", so_far, maxsplit=1)[0]
                    is_type = re.search(r"\b(?:struct|class|enum|union)\b", so_far)
                    pending_function = bool(top_level(head_part, "(")) and not is_type \
                        and "=" not in so_far
                depth += 1
                statement.append(" ")
            elif c == "}":
                if depth == 0:
                    break
                depth -= 1
                if depth == 0 and pending_function:
                    statement, pending_function = [], False
            elif c == ";" and depth == 0:
                count += members_in("".join(statement))
                statement = []
            elif depth == 0:
                statement.append(c)
            i += 1
        line = code.count("\n", 0, head.start()) + 1
        yield line, head.group(2), count


# --- driver ------------------------------------------------------------------------------

def tracked_sources(root):
    try:
        listed = subprocess.run(["git", "ls-files", "*.cc", "*.h"], cwd=root, check=True,
                                capture_output=True, text=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        listed = []
        for folder, _, names in os.walk(root):
            if any(part in (".git", "build", "third_party") for part in folder.split(os.sep)):
                continue
            listed += [os.path.relpath(os.path.join(folder, name), root) for name in names
                       if name.endswith((".cc", ".h"))]
    return sorted(listed)


def check(root):
    violations = []
    for path in tracked_sources(root):
        full = os.path.join(root, path)
        if not os.path.isfile(full):
            continue
        with open(full, encoding="utf-8", errors="replace") as f:
            text = f.read()
        lines = text.count("\n") + (0 if text.endswith("\n") or not text else 1)
        if lines > MAX_LINES:
            violations.append("%s:%d: file has %d lines (at most %d)" %
                              (path, lines, lines, MAX_LINES))
        if not path.startswith("include/"):
            continue
        for line, name, count in struct_fields(text):
            if count > MAX_FIELDS:
                violations.append("%s:%d: %s has %d data members (at most %d)" %
                                  (path, line, name, count, MAX_FIELDS))
        previous = (0, "")
        for line, comment in comment_lines(text):
            reason = measurement_in(comment, previous[1] if previous[0] == line - 1 else "")
            previous = (line, comment)
            if reason:
                violations.append("%s:%d: comment reports a measurement (%s): %s" %
                                  (path, line, reason, comment))
    return violations


# Comment lines the measurement heuristic must pass (contracts) and flag (narratives).
CONTRACTS = [
    "Likelihood resolution, pixels; in mm along the viewing ray.",
    "Fixed limits (low < high), weights in [0, 1] and radii in (0, 500] mm.",
    "every radius is jittered by up to +-15 % with a seeded generator.",
    "Distances are truncated at T = 10 px (Sec. 4); default 2 px, at most 5 %.",
    "StopRequested() is polled every 50 ms; then SIGKILL after 5 s.",
    "to at least this many frames at 30 fps; Eq. (8): Tr(L^T A L).",
    "When the pelvis travels less than 100 mm the direction is undefined.",
    "the same seed gives the same output; runs in parallel; 0: one per core.",
    "floored (1 mm/s, 0.001 rad/s) so the model always predicts and diffuses.",
    "its pelvis known to 1 mm; the spacing is width / 160 pixels, at least 1.",
]
NARRATIVES = [
    "1 mode 68.9 mm mean error, 3 modes 73.3, 5 modes 75.4",
    "at 320 x 240 the MHT's error fell from 145 to 112 mm on CMU 39",
    "docs/PERFORMANCE.md, \"The heading guide\"). false: one pass, as before.",
    "frames over 200 mm per camera 6 / 9 / 3 / 9 % -> 2 / 1 / 5 / 7 %.",
    "mm there (73.5 against 68.9). On the chained long walk",
    "(CMU 39, seed 1, 4 cameras): the second gains, the third no longer.",
    "Over CMU 39 clips 01/05/09 x 4 cameras (36 runs): better",
    "2000 frames x 30 components train in 31 s of one core",
    "the variance rising from 0.33 to 1.3-1.7 x that of the displacement",
    "depth random-walk (20 mm gave 100+ mm depth errors within a clip)",
    "a walker 6-8 m away is only 35-60 pixels tall, and the cost 1,475 mm/s",
]


def self_test():
    failures = ["contract flagged (%s): %s" % (measurement_in(c), c) for c in CONTRACTS
                if measurement_in(c)]
    failures += ["narrative passed: %s" % n for n in NARRATIVES if not measurement_in(n)]
    fields = list(struct_fields(
        "struct A {\n int a = 1, b;\n std::map<int, int> m;\n void F(int x) { y = x; }\n"
        " static constexpr int kN = 3;\n struct B { int c; int d; };\n"
        " std::function<void(int)> callback;\n bool Check(std::string* error) const;\n"
        " using V = std::vector<int>;\n private:\n int e_{0};\n};\n"))
    if [(name, count) for _, name, count in fields] != [("A", 5), ("B", 2)]:
        failures.append("struct fields: %s" % fields)
    for failure in failures:
        print("self-test: " + failure)
    print("check_architecture self-test: %s" % ("FAILED" if failures else "ok"), file=sys.stderr)
    return 1 if failures else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--report", action="store_true",
                        help="list the violations and exit 0")
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), ".."),
                        help="the repository root (default: this script's parent folder)")
    parser.add_argument("--self-test", action="store_true",
                        help="run the heuristics on fixed examples and exit")
    args = parser.parse_args()
    if args.self_test:
        return self_test()
    violations = check(os.path.abspath(args.root))
    for violation in violations:
        print(violation)
    if violations:
        print("check_architecture: %d violation(s)" % len(violations), file=sys.stderr)
        return 0 if args.report else 1
    print("check_architecture: ok", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
