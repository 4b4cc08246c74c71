#!/usr/bin/env python3
"""Rewrite source comments that cite documents outside the repository.

Comments in src/**/*.rs, tests/**/*.rs and benches/**/*.rs used to cite the
project's private reading notes ("NOTES section 5", "NOTES §2", "(NOTES ...)"),
the measured Rapier notes ("RAPIER_NOTES") and tracker issues ("issue 3",
"issue 2 section 7", "per issue 3"). This script rewrites them to cite the
paper (section, table) and the repository's own docs:

  NOTES section N   -> paper Section X; docs/paper-readings.md, '<heading>'
  RAPIER_NOTES      -> docs/rapier-facts.md, '<heading>'
  issue N [...]     -> dropped, with the sentence kept readable

It works by pattern on whatever tree it is run in (files may have moved), only
inside comments (a small Rust lexer tells comments from code and strings),
follows a citation across the line break of a comment, re-wraps a comment line
that grew too long, and is idempotent: a second run changes nothing. Two
citations outside comments are renamed too: the constant `NOTES_ROWS` (to
`N_PAPER_ROWS` everywhere it is used; the name sorts where the old one did,
so rustfmt's import order still holds) and the "NOTES row" column header of
the reproduce report (to "paper row"). Run `cargo fmt` after it all the same.

Every change is printed as `file:line: old -> new`. Whatever it cannot fix is
listed at the end as UNFIXED (exit status 0; 1 with --check if anything would
change or is left).

Usage: python3 scripts/fix_citations.py [--dry-run] [--check] [ROOT]
ROOT defaults to the current directory if it has src/, else the repository
holding this script.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from pathlib import Path

# --------------------------------------------------------------------------
# Where the citations go.

PAPER_DOC = "docs/paper-readings.md"
RAPIER_DOC = "docs/rapier-facts.md"

# NOTES section -> (paper reference, key that shows the paper reference is
# already written nearby, docs/paper-readings.md heading).
NOTES_SECTIONS = {
    1: ("paper Section 2, Table 3", r"Table 3|Section 5\.1", "Arm model"),
    2: ("paper Section 2.2", r"Section 2\.2", "Inverse kinematics"),
    3: ("paper Section 3", r"Sections? 3(?:\.\d)?\b", "Hybrid control law"),
    4: ("paper Sections 4.2-4.3", r"Sections? 4\.[23]", "Dynamic impedance"),
    5: ("paper Section 5.2", r"Section 5\.2", "Contact model"),
    6: ("paper Table 4, Section 6", r"Table 4", "Task and cases"),
}
# NOTES section 4 about Table 5 / fixed impedance, section 6 about the table
# of results.
FIXED_IMPEDANCE = ("paper Section 4.1, Table 5", r"Table 5", "Fixed impedance")
RESULTS_TABLE = ("paper Section 6", r"Section 6\b", "Paper results table")
RESULTS_WORDS = re.compile(r"\b(?:table|rows?|figures?|results?|met|verdicts?|reproduce)\b", re.I)

# docs/rapier-facts.md headings, chosen by the words around the citation.
RAPIER_HEADINGS = [
    # The section names of the notes these facts were first written in.
    (r"^.Versions and types.$", "Versions"),
    (r"^.Multibody arm.$", "Multibody setup"),
    (r"^.Joint torques and external forces.$", "Torque injection"),
    (r"^.Surfaces for contact queries.$", "Surfaces outside the collider set"),
    (r"^.Step time.*.$", "Step times"),
    (r"solver|iteration|exact|M\^-1", "Solver iterations and exactness"),
    (r"semi-implicit|augmented|Coriolis", "Semi-implicit step"),
    (r"default damping|joint damping|damping_mut|0\.1 N m s", "Default joint damping"),
    (r"quarantin|NaN|non-finite", "Quarantine of non-finite state"),
    (r"energy|drift|dissipat", "Energy drift"),
    (r"torque|add_torque|generali[sz]ed.force|add_force", "Torque injection"),
    (r"collider|HalfSpace|half-space|project_point|surface", "Surfaces outside the collider set"),
    (r"ns per|query cost|distance_to", "Query costs"),
    (r"step time|us per step|\bus\b", "Step times"),
    (r"glam|nalgebra|DVec3|DPose3|convert", "glam and nalgebra types"),
    (r"multibody|substep|twist|free joint|ndofs|forward_kinematics|apply_displacements|mass properties|gravity|linvel|angvel",
     "Multibody setup"),
    (r"version|0\.36|parry|build", "Versions"),
]

# --------------------------------------------------------------------------
# Patterns. `W` is the space between two words: blanks, or the line break of
# a line comment and the next line's comment marker.

W = r"(?:[ \t]*\n[ \t]*//[/!]?[ \t]*|[ \t]+)"
NOTE_SEC = (
    rf"NOTES(?:\.md)?,?{W}?(?:[Ss]ection|[Ss]ec\.?|§){W}?(?P<n>\d)(?:\.\d+)?"
    rf"|(?:[Ss]ection|§){W}?(?P<n2>\d)(?:\.\d+)?{W}(?:of|in){W}(?:the{W})?NOTES(?:\.md)?"
)
ISS = (
    rf"(?<![/\w])[Ii]ssues?{W}#?\d+(?:{W}?(?:and|&|-|–){W}?#?\d+)?"
    rf"(?:,?{W}(?:[Ss]ection|[Ss]ec\.?|§){W}?\d+(?:\.\d+)?(?:{W}?\([a-z]\))?)?"
)
AFTER = rf"(?P<after>[ \t]+\()?"


def section_of(m: re.Match) -> int:
    return int(m.group("n") or m.group("n2"))


# --------------------------------------------------------------------------
# A small Rust lexer: which characters are comments, which string literals.

CODE, COMMENT, STRING = 0, 1, 2


def classify(text: str) -> list[int]:
    kind = [CODE] * len(text)
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            for k in range(i, j):
                kind[k] = COMMENT
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            for k in range(i, j):
                kind[k] = COMMENT
            i = j
        elif c == '"' or (c in "rb" and re.match(r'(?:b?r#*"|b")', text[i:i + 8])
                          and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_"))):
            m = re.match(r'(b?)(r(#*))?"', text[i:])
            if m.group(2):  # raw string
                end = '"' + m.group(3)
                j = text.find(end, i + m.end())
                j = n if j < 0 else j + len(end)
            else:
                j = i + m.end()
                while j < n and text[j] != '"':
                    j += 2 if text[j] == "\\" else 1
                j = min(j + 1, n)
            for k in range(i, j):
                kind[k] = STRING
            i = j
        elif c == "'":
            # A char literal ('a', '\n', '\u{..}') or a lifetime ('a).
            m = re.match(r"'(?:\\(?:u\{[0-9a-fA-F]+\}|x..|.)|[^\\'\n])'", text[i:])
            if m:
                for k in range(i, i + m.end()):
                    kind[k] = STRING
                i += m.end()
            else:
                i += 1
        else:
            i += 1
    return kind


def in_kind(kind: list[int], text: str, start: int, end: int, want: int) -> bool:
    """Every non-blank character of text[start:end] is of kind `want`, and a
    line break inside it joins two comment lines that both have text."""
    for k in range(start, end):
        if text[k] == "\n":
            lo = text.rfind("\n", 0, k) + 1
            if k == 0 or kind[k - 1] != want or text[lo:k].strip() in ("//", "///", "//!"):
                return False
        elif kind[k] != want and text[k] not in " \t":
            return False
    return True


# --------------------------------------------------------------------------
# Context of a match.


def comment_context(text: str, start: int, end: int, before: int = 400, after: int = 250) -> tuple[str, str]:
    """The comment text around a match, within its comment block."""
    lo = max(0, start - before)
    hi = min(len(text), end + after)
    pre, post = text[lo:start], text[end:hi]
    # Stop at a blank comment line or a line that is not a comment.
    lines = pre.split("\n")
    keep = [lines[-1]]
    for line in reversed(lines[:-1]):
        s = line.strip()
        if not s.startswith("//") or s in ("//", "///", "//!"):
            break
        keep.append(line)
    pre = "\n".join(reversed(keep))
    lines = post.split("\n")
    keep = [lines[0]]
    for line in lines[1:]:
        s = line.strip()
        if not s.startswith("//") or s in ("//", "///", "//!"):
            break
        keep.append(line)
    post = "\n".join(keep)
    strip = lambda s: re.sub(r"\n[ \t]*//[/!]?[ \t]*", " ", s)
    return strip(pre), strip(post)


def inside_paren(pre: str) -> bool:
    depth = 0
    for c in reversed(pre):
        if c == ")":
            depth += 1
        elif c == "(":
            if depth == 0:
                return True
            depth -= 1
    return False


def same_line(pre: str, post: str) -> str:
    return pre.rsplit("\n", 1)[-1] + post.split("\n", 1)[0]


def notes_target(n: int, pre: str, post: str) -> tuple[str, str, str]:
    window = pre[-200:] + " " + post[:200]
    if n == 6 and RESULTS_WORDS.search(window):
        return RESULTS_TABLE
    if n == 4 and re.search(r"Table 5|fixed", window, re.I):
        return FIXED_IMPEDANCE
    return NOTES_SECTIONS.get(n, ("the paper", r"$^", ""))


def cite(n: int, pre: str, post: str, paren: bool, force_paper: bool = False) -> str:
    paper, key, heading = notes_target(n, pre, post)
    doc = f"{PAPER_DOC}, '{heading}'" if heading else PAPER_DOC
    near = pre[-120:] + post[:120]
    if not force_paper and re.search(key, near):
        return doc
    return f"{paper}; {doc}" if paren else f"{paper} ({doc})"


def rapier_heading(pre: str, post: str, named: str = "") -> str:
    """The heading a RAPIER_NOTES citation means: from the section it names,
    else from the words of its own sentence, else from the paragraph."""
    sentence = re.split(r"(?<=[.!?])\s+(?=[A-Z`])", pre)[-1][-160:] + " " + post[:80]
    for window in (named, sentence, pre[-300:] + " " + post[:100]):
        if not window:
            continue
        for pattern, heading in RAPIER_HEADINGS:
            if re.search(pattern, window, re.I):
                return heading
    return ""


# --------------------------------------------------------------------------
# Rules. Each takes (match, text) and returns the replacement, or None to
# leave the match alone.


def url_on_line(text: str, start: int) -> bool:
    lo = text.rfind("\n", 0, start) + 1
    hi = text.find("\n", start)
    line = text[lo:hi if hi >= 0 else len(text)]
    return bool(re.search(r"https?://\S+/(?:issues|pull)/\d+", line))


def merge_after(replacement: str, m: re.Match) -> str:
    """`X (a) (b)` reads badly: an inserted parenthesis followed by another
    opens the next one with `; ` instead."""
    after = m.groupdict().get("after")
    if not after:
        return replacement
    if replacement.endswith(")"):
        return replacement[:-1] + "; "
    return replacement + after


def capitalise_like(word: str, like: str) -> str:
    return word[:1].upper() + word[1:] if like[:1].isupper() else word


RULES: list[tuple[str, str, object]] = []


def rule(name: str, pattern: str):
    def register(fn):
        RULES.append((name, pattern, fn))
        return fn
    return register


# ---- issues (first, so that "(NOTES section 6, issue 4 section 5)" leaves
# a plain NOTES citation behind).

@rule("issue: the scenario files of the issue", rf"the{W}scenario{W}files{W}of{W}the{W}(?:\w+{W})?issue\b")
def _(m, text, pre, post):
    return "the paper's scenario files"


@rule("issue: in the issue notes", rf"\bin{W}the{W}issue(?:'s)?{W}notes\b")
def _(m, text, pre, post):
    return "in the README's results table"


@rule("issue: the issue states", rf"{W}the{W}issue{W}(?:states|says|gives|asks{W}for|requires)\b")
def _(m, text, pre, post):
    return ""


@rule("issue: whole parenthesis", rf"(?:[ \t]*\n[ \t]*//[/!]?[ \t]*|[ \t]*)\({ISS}\)")
def _(m, text, pre, post):
    return ""


@rule("issue: first item of a parenthesis", rf"\({ISS}{W}?(?P<sep>[;,:]){W}")
def _(m, text, pre, post):
    # "(issue 3: at least 1e5 N/m)": what follows the colon is what the
    # issue asked for.
    return "(a project requirement: " if m.group("sep") == ":" else "("


@rule("issue: later item of a parenthesis", rf"{W}?[;,]{W}{ISS}(?={W}?[;,)])")
def _(m, text, pre, post):
    return ""


@rule("issue: per/see/as in issue",
      rf"(?:{W}?[,;])?{W}(?:per|see|from|following|(?:as{W}(?:specified|required|asked|stated|given|set){W})?(?:in|by)){W}{ISS}")
def _(m, text, pre, post):
    return ""


@rule("issue: of issue", rf"{W}of{W}{ISS}")
def _(m, text, pre, post):
    return ""


# ---- NOTES


@rule("NOTES: with its paper section", rf"(?:{NOTE_SEC})(?P<sep>{W}?[,;]){W}(?:the{W})?paper(?:'s)?{W}(?P<ps>(?:Sections?|Table){W}[\d.]+(?:-[\d.]+)?)")
def _(m, text, pre, post):
    n = section_of(m)
    _, _, heading = notes_target(n, pre, post)
    ps = re.sub(W, " ", m.group("ps"))
    doc = f"{PAPER_DOC}, '{heading}'"
    return f"paper {ps}; {doc}" if inside_paren(pre) else f"paper {ps} ({doc})"


@rule("NOTES: the table of section 6", rf"(?P<the>[Tt]he){W}(?:results{W})?table{W}(?:of|in){W}(?:{NOTE_SEC}){AFTER}")
def _(m, text, pre, post):
    t = capitalise_like("the paper's results table", m.group("the"))
    paren = inside_paren(pre)
    return merge_after(t + (f", {PAPER_DOC}, 'Paper results table'" if paren
                            else f" ({PAPER_DOC}, 'Paper results table')"), m)


@rule("NOTES: section 6's table", rf"(?:{NOTE_SEC})'s{W}(?:results{W})?table{AFTER}")
def _(m, text, pre, post):
    t = "The paper's results table" if sentence_start(pre) else "the paper's results table"
    paren = inside_paren(pre)
    return merge_after(t + (f", {PAPER_DOC}, 'Paper results table'" if paren
                            else f" ({PAPER_DOC}, 'Paper results table')"), m)


@rule("NOTES: figure/row of section 6", rf"(?P<what>\b(?:figures?|rows?|entries|entry|numbers?)){W}of{W}(?:{NOTE_SEC}){AFTER}")
def _(m, text, pre, post):
    if section_of(m) != 6:
        return None
    what = re.sub(W, " ", m.group("what"))
    paren = inside_paren(pre)
    return merge_after(f"{what} of the paper's results table"
                       + (f", {PAPER_DOC}, 'Paper results table'" if paren
                          else f" ({PAPER_DOC}, 'Paper results table')"), m)


@rule("NOTES: in/of section N", rf"(?P<prep>\b(?:in|of|from|per)){W}(?:{NOTE_SEC}){AFTER}")
def _(m, text, pre, post):
    n = section_of(m)
    paper, _, heading = notes_target(n, pre, post)
    prep = m.group("prep")
    if prep == "in" and re.search(r"the paper's[^()]{0,60}$", pre):
        prep, paper = "of", paper.replace("paper ", "")
    if prep == "per":
        prep = "as in"
    return merge_after(f"{prep} {paper} ({PAPER_DOC}, '{heading}')", m)


@rule("NOTES: (NOTES section N)", rf"\((?:{NOTE_SEC})\)")
def _(m, text, pre, post):
    return "(" + cite(section_of(m), pre + "(", ")" + post, True, force_paper=False) + ")"


def sentence_start(pre: str) -> bool:
    return re.search(r"(?:^|[.!?]\s+|//[/!]?\s*)$", pre) is not None


@rule("NOTES: section N", rf"(?:{NOTE_SEC}){AFTER}")
def _(m, text, pre, post):
    paren = inside_paren(pre)
    new = cite(section_of(m), pre, post, paren)
    if sentence_start(pre):
        new = new[:1].upper() + new[1:]
    return merge_after(new, m)


@rule("NOTES: names it", rf"\(NOTES{W}names{W}it\)")
def _(m, text, pre, post):
    return f"(see {PAPER_DOC})"


@rule("RAPIER_NOTES", rf"(?:the{W})?RAPIER_NOTES(?:\.md)?(?:,?{W}(?:(?:section|§){W}?)?(?P<named>'[^'\n]*'|\"[^\"\n]*\"|(?<=§)\d+|(?<=section )\d+))?{AFTER}")
def _(m, text, pre, post):
    heading = rapier_heading(pre, post, m.group("named") or "")
    doc = f"{RAPIER_DOC}, '{heading}'" if heading else RAPIER_DOC
    if not inside_paren(pre) and not re.search(r"(?:see|in|from)\W*$", pre):
        doc = f"see {doc}"
    return merge_after(doc, m)


@rule("NOTES: bare", rf"(?:(?:[Tt]he|[Oo]ur){W})?(?:(?:paper|reading){W})?(?<![\w/])NOTES(?:\.md)?(?![\w])")
def _(m, text, pre, post):
    return PAPER_DOC


# Outside comments: a constant and a report header.
CODE_RULES = [
    (re.compile(r"\bNOTES_ROWS\b"), "N_PAPER_ROWS", (CODE, STRING)),
    (re.compile(r"\bNOTES row\b"), "paper row", (STRING,)),
]

LEFTOVER = re.compile(r"NOTES|[Ii]ssues? #?[0-9]")


# --------------------------------------------------------------------------
# Applying the rules to one file.


def apply_rules(text: str) -> str:
    for name, pattern, fn in RULES:
        regex = re.compile(pattern)
        pos = 0
        while True:
            kind = classify(text)
            for m in regex.finditer(text, pos):
                if not in_kind(kind, text, m.start(), m.end(), COMMENT):
                    continue
                if name.startswith("issue") and url_on_line(text, m.start()):
                    continue
                pre, post = comment_context(text, m.start(), m.end())
                new = fn(m, text, pre, post)
                if new is None:
                    continue
                text = text[:m.start()] + new + text[m.end():]
                pos = m.start() + len(new)
                break
            else:
                break
    kind = classify(text)
    for regex, new, kinds in CODE_RULES:
        out, last = [], 0
        for m in regex.finditer(text):
            if kind[m.start()] in kinds:
                out.append(text[last:m.start()] + new)
                last = m.end()
        out.append(text[last:])
        text = "".join(out)
    return text


COMMENT_LINE = re.compile(r"^(?P<prefix>[ \t]*//[/!]?[ \t]?)(?P<body>.*)$")
# A word, a `code span` or a 'Heading' (kept whole); "dt = 1e-4" stays on one line.
_ATOM = r"(?:`[^`]*`|'[A-Z][^'\n]*'|[^\s`])+"
TOKEN = re.compile(rf"{_ATOM}(?: = {_ATOM})*")
WIDTH = 80


def tidy(line: str) -> str:
    """Spacing left behind by a removed citation, on a changed comment line."""
    m = COMMENT_LINE.match(line)
    if not m:
        return line
    body = m.group("body")
    body = re.sub(r"(?<=\S)  +(?=\S)", " ", body)
    body = re.sub(r" +([,.;:)])", r"\1", body)
    body = re.sub(r"\( +", "(", body)
    body = re.sub(r"\(\)", "", body)
    body = re.sub(r"([,;]){2,}", r"\1", body)
    return (m.group("prefix") + body).rstrip()


def continuation(line: str, prefix: str) -> bool:
    m = COMMENT_LINE.match(line)
    return bool(m) and m.group("prefix") == prefix and re.match(r"[a-z(\[]", m.group("body") or "") is not None


def reflow(lines: list[str], changed: set[int]) -> list[str]:
    """Re-wraps changed comment lines longer than WIDTH (or than they were)."""
    out = list(lines)
    fence = False
    i = 0
    while i < len(out):
        m = COMMENT_LINE.match(out[i])
        if m and m.group("body").lstrip().startswith("```"):
            fence = not fence
        if i in changed and m and not fence and len(out[i]) > WIDTH:
            prefix, body = m.group("prefix"), m.group("body")
            tokens = [t.group(0) for t in TOKEN.finditer(body)]
            lead = re.match(r"\s*", body).group(0)
            head: list[str] = []
            while tokens:
                candidate = prefix + lead + " ".join(head + [tokens[0]])
                if head and len(candidate) > WIDTH:
                    break
                head.append(tokens.pop(0))
            if tokens:
                out[i] = prefix + lead + " ".join(head)
                rest = " ".join(tokens)
                if i + 1 < len(out) and continuation(out[i + 1], prefix):
                    nm = COMMENT_LINE.match(out[i + 1])
                    out[i + 1] = prefix + rest + " " + nm.group("body")
                else:
                    indent = "  " if re.match(r"\s*[-*] ", body) else ""
                    out.insert(i + 1, prefix + lead + indent + rest)
                    changed = {c + 1 if c > i else c for c in changed}
                changed.add(i + 1)
        i += 1
    return out


def fix_text(text: str) -> str:
    new = apply_rules(text)
    if new == text:
        return text
    old_lines, new_lines = text.split("\n"), new.split("\n")
    changed: set[int] = set()
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, old_lines, new_lines, autojunk=False).get_opcodes():
        if tag != "equal":
            changed.update(range(j1, j2))
    new_lines = [tidy(l) if k in changed else l for k, l in enumerate(new_lines)]
    return "\n".join(reflow(new_lines, changed))


def report(path: str, old: str, new: str) -> None:
    a, b = old.split("\n"), new.split("\n")
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        if tag == "equal":
            continue
        olds = [l.strip() for l in a[i1:i2]]
        news = [l.strip() for l in b[j1:j2]]
        if len(olds) == len(news):
            for k, (o, n) in enumerate(zip(olds, news)):
                print(f"{path}:{i1 + 1 + k}: {o} -> {n}")
        else:
            # Lines joined or split: the whole chunk, lines separated by " ⏎ ".
            where = f"{i1 + 1}" if i2 - i1 <= 1 else f"{i1 + 1}-{i2}"
            print(f"{path}:{where}: {' ⏎ '.join(olds) or '(nothing)'} -> {' ⏎ '.join(news) or '(nothing)'}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("root", nargs="?", help="repository root (default: . if it has src/)")
    ap.add_argument("--dry-run", action="store_true", help="print the changes, write nothing")
    ap.add_argument("--check", action="store_true", help="like --dry-run; exit 1 if anything would change or is left")
    args = ap.parse_args()
    if args.root:
        root = Path(args.root)
    elif Path("src").is_dir():
        root = Path(".")
    else:
        root = Path(__file__).resolve().parent.parent
    write = not (args.dry_run or args.check)
    files = sorted(p for d in ("src", "tests", "benches") for p in (root / d).rglob("*.rs"))
    changes, leftovers = 0, []
    for path in files:
        old = path.read_text(encoding="utf-8")
        new = fix_text(old)
        rel = path.relative_to(root).as_posix()
        if new != old:
            changes += 1
            report(rel, old, new)
            if write:
                path.write_text(new, encoding="utf-8")
        for k, line in enumerate(new.split("\n"), 1):
            if LEFTOVER.search(line) and not re.search(r"https?://\S+/(?:issues|pull)/\d+", line):
                leftovers.append(f"{rel}:{k}: {line.strip()}")
    print(f"{changes} file(s) {'changed' if write else 'to change'}; {len(files)} scanned.")
    if leftovers:
        print("UNFIXED (rewrite by hand):")
        for l in leftovers:
            print("  " + l)
    if args.check and (changes or leftovers):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
