#!/usr/bin/env python3
"""Keeps the repository's account of the method, and the references into it, true.

    python3 tests/docs_check.py [REPO_ROOT]     (ctest: Docs.MethodAndCitations)

Over every tracked text file (git ls-files, new files that git does not ignore included; without
git, every file outside build folders):

1. every citation "method.md X" names a part, section or subsection that docs/method.md has as a
   heading ("method.md A.3", "method.md B.7.1", "method.md Part B", "method.md B's", ranges
   "method.md A.5-A.7" and lists "method.md B.2/B.6" by their ends), every "method.md eq. N" an
   equation number of its Part A, and every bare section number such as "(B.6)" a section too;
2. nothing names the outside reference file (the upper-case word) or the folder above the
   repository that held it ("../" + "shared"), except under the paths in ALLOWED_OUTSIDE; the
   Markdown pages do not speak of "the spec" either (a file format's "specification" is fine);
3. nothing cites an issue number ("issue 5", "issue #3", "issues 2");
4. every relative link in README.md and docs/*.md ([text](target), images, <img src>, <a href>)
   resolves to a tracked file or folder of the repository, and a #fragment into a Markdown page to
   one of its headings (GitHub's anchors).

Each problem is printed as FILE:LINE: message; the exit status is 1 if there is any, else 0. This
file itself is exempt from checks 2 and 3, since it has to spell the patterns out.
"""

import os
import re
import subprocess
import sys
import unicodedata

METHOD = "docs/method.md"
SELF = "tests/docs_check.py"
# Paths (prefixes) that may name the outside reference: CI's own set-up.
ALLOWED_OUTSIDE = (".ci/",)
BUILD_DIRS = {".git", "build", "out", "node_modules", "__pycache__"}

SECTION = r"[AB](?:\.\d+)+"
CITATION = re.compile(
    r"method\.md\s+(?:"
    r"(?P<part>Part\s+[AB])(?![\w])"
    r"|(?P<eq>eqs?\.\s*\d+(?:\s*[-\u2013]\s*\d+)?)"
    r"|(?P<ids>[AB](?:\.\d+)*(?:\s*[-\u2013/]\s*[AB](?:\.\d+)*)*)(?![\w.]*\d)(?![A-Za-z0-9_])"
    r")"
)
BARE_SECTION = re.compile(r"(?<![\w.\-/])(" + SECTION + r")(?![\w]|\.\d)")
OUTSIDE = [
    (re.compile(r"\.\./" + "shared"), "names the folder above the repository"),
    (re.compile(r"\b" + "SP" + "EC" + r"\b"), "names the outside reference file; cite docs/method.md"),
]
THE_SPEC = re.compile(r"\b" + "spec" + r"s?\b", re.IGNORECASE)
ISSUE = re.compile(r"\bissues?\s+#?\s*\d+|\bissue\s*#\s*\d+", re.IGNORECASE)
LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+[\"'][^)]*[\"'])?\s*\)")
HTML_LINK = re.compile(r"<(?:img|a)\b[^>]*?\b(?:src|href)\s*=\s*[\"']([^\"']+)[\"']", re.IGNORECASE)
REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s{0,3}(```|~~~)")
EQ_TAG = re.compile(r"\\qquad\s*((?:\(\d+\)\s*,?\s*)+)")


class Problems:
    def __init__(self):
        self.items = []

    def add(self, path, line, message):
        self.items.append("%s:%d: %s" % (path, line, message))


def tracked_files(root):
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z", "--cached", "--others", "--exclude-standard"], check=True, capture_output=True).stdout
        files = [f for f in out.decode("utf-8", "replace").split("\0") if f]
        if files:
            return sorted(files)
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for base, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in BUILD_DIRS and not d.startswith("build"))
        for name in names:
            files.append(os.path.relpath(os.path.join(base, name), root).replace(os.sep, "/"))
    return sorted(files)


def read_text(root, rel):
    """The file's text, or None for a binary or unreadable file."""
    try:
        with open(os.path.join(root, rel), "rb") as f:
            data = f.read()
    except OSError:
        return None
    if b"\0" in data[:8192]:
        return None
    return data.decode("utf-8", "replace")


def markdown_lines(text):
    """(line number, line) of a Markdown text outside fenced code blocks."""
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        m = FENCE.match(line)
        if m:
            if fence is None:
                fence = m.group(1)
            elif m.group(1) == fence:
                fence = None
            continue
        if fence is None:
            yield number, line


def slug(heading):
    """GitHub's anchor for a heading's text (github-slugger): markup dropped, lower case,
    punctuation removed, each space a hyphen."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # links: their text
    text = re.sub(r"<[^>]+>", "", text)                          # inline HTML
    text = text.replace("`", "").replace("*", "")
    text = re.sub(r"(?<![\w])_+|_+(?![\w])", "", text)           # _emphasis_, not snake_case
    out = []
    for ch in text.lower():
        cat = unicodedata.category(ch)
        if ch in " -_" or cat[0] in "LN" or cat == "Mn":
            out.append("-" if ch == " " else ch)
    return "".join(out)


def anchors(text):
    seen = {}
    result = set()
    for _, line in markdown_lines(text):
        m = HEADING.match(line)
        if not m:
            continue
        base = slug(m.group(2))
        n = seen.get(base, 0)
        result.add(base if n == 0 else "%s-%d" % (base, n))
        seen[base] = n + 1
    return result


def method_index(text):
    """The parts and sections docs/method.md has as headings, and Part A's equation numbers (the
    "\\qquad (N)" tags of its display equations)."""
    sections, equations = set(), set()
    part_from = []  # (line number, part) where a part's heading starts it
    for number, line in markdown_lines(text):
        h = HEADING.match(line)
        if not h:
            continue
        title = h.group(2).strip()
        p = re.match(r"Part\s+([AB])\b", title)
        if p:
            sections.update({"Part " + p.group(1), p.group(1)})
            part_from.append((number, p.group(1)))
        s = re.match(r"(" + SECTION + r")\b", title)
        if s:
            sections.add(s.group(1))
    part, k = None, 0
    for number, line in enumerate(text.splitlines(), 1):
        while k < len(part_from) and part_from[k][0] <= number:
            part = part_from[k][1]
            k += 1
        if part == "A":
            for tags in EQ_TAG.findall(line):
                equations.update(int(n) for n in re.findall(r"\d+", tags))
    return sections, equations


def check_citations(rel, text, sections, equations, problems):
    for number, line in enumerate(text.splitlines(), 1):
        cited_spans = []
        for m in CITATION.finditer(line):
            cited_spans.append(m.span())
            if m.group("part"):
                name = re.sub(r"\s+", " ", m.group("part"))
                if name not in sections:
                    problems.add(rel, number, "cites %s, which docs/method.md has no heading for" % ("method.md " + name))
            elif m.group("eq"):
                for n in (int(x) for x in re.findall(r"\d+", m.group("eq"))):
                    if n not in equations:
                        problems.add(rel, number, "cites method.md eq. %d, which Part A of docs/method.md does not number" % n)
            else:
                for ident in re.split(r"\s*[-\u2013/]\s*", m.group("ids")):
                    if ident not in sections:
                        problems.add(rel, number, "cites method.md %s, which docs/method.md has no heading for" % ident)
        if rel.startswith("tests/data/"):
            continue
        for m in BARE_SECTION.finditer(line):
            if any(a <= m.start() < b for a, b in cited_spans):
                continue
            if m.group(1) not in sections:
                problems.add(rel, number, "section number %s is not a section of docs/method.md (cite it as "
                             "\"method.md X\" with an existing X, or rephrase if it is no citation)" % m.group(1))


def check_outside_and_issues(rel, text, problems):
    if rel == SELF:
        return
    allowed = rel.startswith(ALLOWED_OUTSIDE)
    markdown = rel.endswith(".md")
    for number, line in enumerate(text.splitlines(), 1):
        if not allowed:
            named = False
            for pattern, why in OUTSIDE:
                if pattern.search(line):
                    problems.add(rel, number, "%s: %r" % (why, pattern.search(line).group(0)))
                    named = True
            if markdown and not named and THE_SPEC.search(line):
                problems.add(rel, number, "speaks of %r: the method's account is docs/method.md" % THE_SPEC.search(line).group(0))
        m = ISSUE.search(line)
        if m:
            problems.add(rel, number, "cites an issue number (%r); say what is meant instead" % m.group(0))


def check_links(rel, text, root, files, dirs, anchor_cache, problems):
    here = os.path.dirname(rel)
    for number, line in markdown_lines(text):
        plain = re.sub(r"(`+)(.+?)\1", "", line)  # inline code is not a link
        targets = [m.group(1) for m in LINK.finditer(plain)]
        targets += [m.group(1) for m in HTML_LINK.finditer(plain)]
        m = REF_DEF.match(plain)
        if m:
            targets.append(m.group(1))
        for target in targets:
            if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target) or target.startswith("//"):
                continue  # http:, https:, mailto: ...
            path, _, fragment = target.partition("#")
            if path:
                resolved = os.path.normpath(os.path.join(here, path)).replace(os.sep, "/")
                if resolved.startswith("../") or resolved == "..":
                    problems.add(rel, number, "link %r leads outside the repository" % target)
                    continue
                resolved = resolved.rstrip("/")
                if resolved not in files and resolved not in dirs:
                    problems.add(rel, number, "link %r: no file %s in the repository" % (target, resolved))
                    continue
            else:
                resolved = rel
            if fragment and resolved.endswith(".md") and resolved in files:
                if resolved not in anchor_cache:
                    anchor_cache[resolved] = anchors(read_text(root, resolved) or "")
                if fragment not in anchor_cache[resolved]:
                    problems.add(rel, number, "link %r: %s has no heading with the anchor #%s" % (target, resolved, fragment))


def main(argv):
    root = os.path.abspath(argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    files = tracked_files(root)
    file_set = set(files)
    dirs = {"."}
    for f in files:
        parts = f.split("/")
        for i in range(1, len(parts)):
            dirs.add("/".join(parts[:i]))
    problems = Problems()
    method_text = read_text(root, METHOD) if METHOD in file_set else None
    if method_text is None:
        problems.add(METHOD, 1, "missing (the repository's account of the method, which the code cites)")
        sections, equations = set(), set()
    else:
        sections, equations = method_index(method_text)
        for needed in ["Part A", "Part B"] + ["A.%d" % i for i in range(1, 8)] + ["B.%d" % i for i in range(1, 10)]:
            if needed not in sections:
                problems.add(METHOD, 1, "has no heading for %s (the numbering the code cites)" % needed)
    anchor_cache = {}
    texts = 0
    for rel in files:
        text = read_text(root, rel)
        if text is None:
            continue
        texts += 1
        check_citations(rel, text, sections, equations, problems)
        check_outside_and_issues(rel, text, problems)
        if rel == "README.md" or (rel.startswith("docs/") and rel.endswith(".md") and rel.count("/") == 1):
            check_links(rel, text, root, file_set, dirs, anchor_cache, problems)
    for item in problems.items:
        print(item)
    if problems.items:
        print("docs_check: %d problem(s) in %d text files (sections of %s: %s)" %
              (len(problems.items), texts, METHOD, " ".join(sorted(sections)) or "none"), file=sys.stderr)
        return 1
    print("docs_check: %d text files, %d sections and %d Part A equations in %s: all citations, paths and links hold" %
          (texts, len(sections), len(equations), METHOD))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
