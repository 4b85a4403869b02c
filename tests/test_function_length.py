"""No library function is longer than MAX_LINES (issue 18): counted from the
line of a function's opening brace to the line of its closing brace, over
the C files of source/render/intern/source."""
import os
import re

SRC = os.path.join(os.path.dirname(__file__), "..", "source", "render", "intern", "source")

# A function this long no longer reads as one step: split it into named helpers.
MAX_LINES = 80

# Functions allowed past MAX_LINES (file, name), each with its reason: none.
ALLOWED = set()


def _strip(text):
    """text without comments, preprocessor lines, string and character
    literals, keeping its line breaks (so line numbers stay)."""
    blank = lambda m: "\n" * m.group(0).count("\n")
    text = re.sub(r"/\*.*?\*/", blank, text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"^[ \t]*#[^\n]*(\\\n[^\n]*)*", blank, text, flags=re.M)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    return re.sub(r"'(\\.|[^'\\\n])'", "' '", text)


def functions(text):
    """[(name, first line, last line)] of the function definitions in C
    source text: each top-level brace block whose head (the text since the
    previous top-level ';' or block) ends with a parameter list and is not a
    struct, enum, union or initialiser."""
    t = _strip(text)
    out, head_start, i = [], 0, 0
    while i < len(t):
        if t[i] == ";":
            head_start = i + 1
        if t[i] != "{":
            i += 1
            continue
        j, depth = i, 0
        while True:
            depth += {"{": 1, "}": -1}.get(t[j], 0)
            j += 1
            if depth == 0 or j == len(t):
                break
        head = re.sub(r"__attribute__\s*\(\((?:[^()]|\([^()]*\))*\)\)", "", t[head_start:i]).strip()
        name = re.search(r"\b([A-Za-z_]\w*)\s*\(", head)
        if (name and head.endswith(")") and "=" not in head.split("(")[0]
                and not re.match(r"(typedef|struct|enum|union)\b", head)):
            out.append((name.group(1), t.count("\n", 0, i) + 1, t.count("\n", 0, j) + 1))
        i = head_start = j
    return out


def library_functions():
    """[(file, name, lines)] over the library's C files."""
    out = []
    for fname in sorted(os.listdir(SRC)):
        if fname.endswith(".c"):
            with open(os.path.join(SRC, fname)) as f:
                out += [(fname, n, b - a + 1) for n, a, b in functions(f.read())]
    return out


def test_counter_sees_functions():
    src = """/* a { comment } */
static const int tab[] = {1, 2};
struct S { int x; };
__attribute__((target("avx2"))) static void
f(int a,
  int b)
{
  if (a) { b = '{'; }
  const char *s = "}}";
}
int g(void) { return 0; }
"""
    assert functions(src) == [("f", 7, 10), ("g", 11, 11)]


def test_counter_finds_the_library():
    found = library_functions()
    names = {n for _, n, _ in found}
    assert len(found) > 400, len(found)
    assert {"light_cache_build", "tex_stack_eval", "RE_render_free"} <= names


def test_no_long_functions():
    long = [(f, n, lines) for f, n, lines in library_functions()
            if lines > MAX_LINES and (f, n) not in ALLOWED]
    assert not long, "functions longer than %d lines: %s" % (MAX_LINES, long)


def test_allow_list_is_current():
    """Each allowed function still exists where the list says (one renamed
    or moved is taken off the list)."""
    defined = {(f, n) for f, n, _ in library_functions()}
    stale = sorted(ALLOWED - defined)
    assert not stale, "gone, remove from ALLOWED: %s" % stale
