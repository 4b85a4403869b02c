"""The stages of source/render call one way (issue 18): the graph of which
library file calls or includes which, derived from the sources, has no
cycle among the medium's consumers and their leaves, and the medium module
is a leaf of them."""
import os
import re

ROOT = os.path.join(os.path.dirname(__file__), "..", "source", "render", "intern")
SRC = os.path.join(ROOT, "source")
INC = os.path.join(ROOT, "include")

# The files issue 18 untangles: their call/include graph must be acyclic.
LAYERED = ["cloud_march", "cloud_cell", "cloud_ms", "shadow", "light_cache", "light_cache_local",
           "light_cache_sunmap", "light_cache_paths", "light_cache_ms", "medium", "texture_stack"]

_DEF = re.compile(r"^(?!static\b)[A-Za-z_][\w \t\*]*?\b([a-z_][a-z0-9_]*)\s*\([^;{]*\)\s*\{",
                  re.M | re.S)


def _strip(text):
    """The text without comments and string literals."""
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    lines = text.split("\n")
    return "\n".join(l if l.lstrip().startswith("#include") else
                     re.sub(r'"(\\.|[^"\\])*"', '""', l) for l in lines)


def _sources():
    out = {}
    for name in sorted(os.listdir(SRC)):
        if name.endswith(".c"):
            with open(os.path.join(SRC, name)) as f:
                out[name[:-2]] = _strip(f.read())
    return out


def _headers():
    out = {}
    for name in sorted(os.listdir(INC)):
        if name.endswith(".h"):
            with open(os.path.join(INC, name)) as f:
                out[name[:-2]] = _strip(f.read())
    return out


def _inline_calls(htext):
    """The names called inside the bodies of a header's static inline
    functions (declarations are not calls)."""
    calls = set()
    for m in re.finditer(r"static\s+inline\b[^;{]*\{", htext):
        depth, i = 1, m.end()
        while depth and i < len(htext):
            depth += {"{": 1, "}": -1}.get(htext[i], 0)
            i += 1
        calls.update(re.findall(r"\b([a-z_][a-z0-9_]*)\s*\(", htext[m.end():i]))
    return calls


def module_graph():
    """module -> modules it depends on: a call of a function another .c file
    defines (extern), or an include of a header that names a .c file and
    defines inline code used by it, resolved to that file."""
    srcs = _sources()
    defined = {}
    for mod, text in srcs.items():
        for m in _DEF.finditer(text):
            defined.setdefault(m.group(1), mod)
    graph = {mod: set() for mod in srcs}
    for mod, text in srcs.items():
        for word in set(re.findall(r"\b([a-z_][a-z0-9_]*)\s*\(", text)):
            owner = defined.get(word)
            if owner is not None and owner != mod:
                graph[mod].add(owner)
    # a header's inline functions run in the includer: follow the calls they make
    headers = _headers()
    for mod, text in srcs.items():
        for inc in re.findall(r'#include\s+"(\w+)\.h"', text):
            for word in _inline_calls(headers.get(inc, "")):
                owner = defined.get(word)
                if owner is not None and owner != mod:
                    graph[mod].add(owner)
    return graph


def include_graph():
    """header -> headers it includes (source/render/intern/include)."""
    graph = {}
    for name, text in _headers().items():
        graph[name] = {h for h in re.findall(r'#include\s+"(\w+)\.h"', text) if h in _headers()}
    return graph


def find_cycle(graph, nodes=None):
    """A cycle in graph restricted to nodes (a list of its nodes) or None."""
    nodes = set(graph if nodes is None else nodes)
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if m not in nodes:
                continue
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state:
                c = visit(m)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(nodes):
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def test_cycle_finder_finds_a_cycle():
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert find_cycle(g) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_graph_sees_calls():
    g = module_graph()
    assert "medium" in g["cloud_march"], g["cloud_march"]
    assert "medium" in g["shadow"], g["shadow"]
    assert "medium" in g["light_cache"], g["light_cache"]
    assert "shadow" in g["cloud_march"]


def test_headers_include_acyclic():
    assert find_cycle(include_graph()) is None


def test_march_shadow_cache_call_one_way():
    g = module_graph()
    assert find_cycle(g, [m for m in LAYERED if m in g]) is None


def test_library_calls_one_way():
    assert find_cycle(module_graph()) is None


def test_light_cache_sweeps_call_down():
    """The light cache's driver calls its sweeps, and they call the leaf of
    shared paths, never back (each file its own module, no merging)."""
    g = module_graph()
    assert {"light_cache_sunmap", "light_cache_local"} <= g["light_cache"], g["light_cache"]
    for sweep in ("light_cache_sunmap", "light_cache_local"):
        assert "light_cache_paths" in g[sweep], g[sweep]
        assert "light_cache" not in g[sweep], g[sweep]
    assert not g["light_cache_paths"] & {"light_cache", "light_cache_sunmap", "light_cache_local"}


def test_medium_is_a_leaf_of_its_consumers():
    g = module_graph()
    consumers = {"cloud_march", "shadow", "light_cache", "light_cache_local", "light_cache_sunmap",
                 "clouds", "sample", "render"}
    assert not (g["medium"] & consumers), g["medium"]
