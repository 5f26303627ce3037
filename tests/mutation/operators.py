"""Mutants of one Python module: small, single changes found with the ast module.

Each mutant replaces the source text of one node (located by its line and column, which the ast
gives in UTF-8 bytes) and leaves every other byte of the file as it was, so a mutant's diff is
one expression or one statement. Operators:

- ``binop``: + ↔ −, * ↔ /, // → /, % → //, ** → *, & ↔ |
- ``compare``: < → <=, <= → <, > → >=, >= → >, == ↔ !=, < ↔ > (and <= ↔ >=), in ↔ not in, is ↔ is not
- ``boolop``: and ↔ or
- ``unary``: drop a ``not`` or a unary minus
- ``constant``: an int n → n + 1, a float 0.0 → 1.0 and x → 1.2·x (180 → 216), True ↔ False
- ``delete``: a statement inside a function (assignment, call, if, for, while, raise, continue,
  break) → ``pass``
- ``swap_args``: the first two positional arguments of a call exchanged
- ``drop_keyword``: one keyword argument of a call left out

Left alone: docstrings, strings and f-strings (messages), annotations, decorators, imports,
module-level statements other than their constants, ``return`` statements (the returned
expression is mutated instead), and lines marked ``# pragma: no mutate``.
"""

from __future__ import annotations

import ast
import copy
import hashlib
from dataclasses import dataclass

BINOP_SWAPS = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.FloorDiv: ast.Div,
    ast.Mod: ast.FloorDiv,
    ast.Pow: ast.Mult,
    ast.BitAnd: ast.BitOr,
    ast.BitOr: ast.BitAnd,
}
COMPARE_SWAPS = {
    ast.Lt: (ast.LtE, ast.Gt),
    ast.LtE: (ast.Lt, ast.GtE),
    ast.Gt: (ast.GtE, ast.Lt),
    ast.GtE: (ast.Gt, ast.LtE),
    ast.Eq: (ast.NotEq,),
    ast.NotEq: (ast.Eq,),
    ast.In: (ast.NotIn,),
    ast.NotIn: (ast.In,),
    ast.Is: (ast.IsNot,),
    ast.IsNot: (ast.Is,),
}
DELETABLE = (
    ast.Assign,
    ast.AugAssign,
    ast.AnnAssign,
    ast.Expr,
    ast.If,
    ast.For,
    ast.While,
    ast.Raise,
    ast.Continue,
    ast.Break,
    ast.With,
    ast.Try,
)
NO_MUTATE = "pragma: no mutate"


@dataclass(frozen=True)
class Mutant:
    module: str  # path inside the package, e.g. "core/angles.py"
    function: str  # qualified name of the enclosing function, "<module>" outside any
    operator: str
    line: int
    start: int  # byte offsets into the UTF-8 source
    end: int
    original: str
    replacement: str
    occurrence: int  # how many identical changes come before this one in the same function

    @property
    def id(self) -> str:
        """Stable across edits elsewhere in the file: no line numbers in it."""
        key = f"{self.original}\x00{self.replacement}\x00{self.occurrence}".encode()
        return f"{self.module}:{self.function}:{self.operator}:{hashlib.sha1(key).hexdigest()[:8]}"

    def apply(self, source: bytes) -> bytes:
        return source[: self.start] + self.replacement.encode() + source[self.end :]

    def describe(self) -> str:
        return f"{self.module}:{self.line} ({self.function}) {self.operator}: {self.original!r} → {self.replacement!r}"


def _offsets(source: bytes) -> list[int]:
    starts, total = [], 0
    for line in source.splitlines(keepends=True):
        starts.append(total)
        total += len(line)
    return starts + [total]


def _expression_replacements(node: ast.AST):
    """(operator, replacement node) pairs for one expression node."""
    if isinstance(node, ast.BinOp) and type(node.op) in BINOP_SWAPS:
        new = copy.deepcopy(node)
        new.op = BINOP_SWAPS[type(node.op)]()
        yield "binop", new
    elif isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in COMPARE_SWAPS:
        for op in COMPARE_SWAPS[type(node.ops[0])]:
            new = copy.deepcopy(node)
            new.ops = [op()]
            yield "compare", new
    elif isinstance(node, ast.BoolOp):
        new = copy.deepcopy(node)
        new.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
        yield "boolop", new
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)):
        yield "unary", copy.deepcopy(node.operand)
    elif isinstance(node, ast.Constant) and isinstance(node.value, (bool, int, float)):
        yield from (("constant", ast.Constant(v)) for v in _constant_changes(node.value))
    elif isinstance(node, ast.Call):
        yield from _call_replacements(node)


def _constant_changes(value):
    if isinstance(value, bool):
        return [not value]
    if isinstance(value, int):
        return [value + 1]
    return [1.0] if value == 0.0 else [value * 1.2]


def _call_replacements(node: ast.Call):
    positional = [a for a in node.args if not isinstance(a, ast.Starred)]
    if len(positional) == len(node.args) >= 2 and ast.dump(node.args[0]) != ast.dump(node.args[1]):
        new = copy.deepcopy(node)
        new.args[0], new.args[1] = new.args[1], new.args[0]
        yield "swap_args", new
    for i, keyword in enumerate(node.keywords):
        if keyword.arg is not None:
            new = copy.deepcopy(node)
            del new.keywords[i]
            yield "drop_keyword", new


class _Collector(ast.NodeVisitor):
    def __init__(self, module: str, source: bytes):
        self.module = module
        self.source = source
        self.lines = source.decode().splitlines()
        self.offsets = _offsets(source)
        self.scope: list[str] = []
        self.in_function = 0
        self.found: list[Mutant] = []
        self.seen: dict[tuple, int] = {}

    # -- places not to look into
    def visit_FunctionDef(self, node):
        self.scope.append(node.name)
        for default in node.args.defaults + [d for d in node.args.kw_defaults if d is not None]:
            self.visit(default)
        self.in_function += 1
        for statement in node.body:
            self.visit(statement)
        self.in_function -= 1
        self.scope.pop()

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_ClassDef(self, node):
        self.scope.append(node.name)
        outer, self.in_function = self.in_function, 0  # a class body declares; its methods run
        for statement in node.body:
            self.visit(statement)
        self.in_function = outer
        self.scope.pop()

    def visit_JoinedStr(self, node):  # f-strings: messages
        pass

    def visit_Import(self, node):
        pass

    visit_ImportFrom = visit_Import

    def visit_AnnAssign(self, node):
        self._statement(node)
        if node.value is not None:
            self.visit(node.value)

    def visit_arg(self, node):  # annotations
        pass

    def visit_Expr(self, node):
        if isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            return  # a docstring
        self._statement(node)
        self.visit(node.value)

    def generic_visit(self, node):
        if isinstance(node, ast.stmt):
            self._statement(node)
        elif isinstance(node, ast.expr):
            for name, replacement in _expression_replacements(node):
                self._add(node, name, _parenthesised(replacement))
        super().generic_visit(node)

    # -- recording
    def _statement(self, node):
        if self.in_function and isinstance(node, DELETABLE) and not self._is_elif(node):
            self._add(node, "delete", "pass")

    def _is_elif(self, node) -> bool:
        return isinstance(node, ast.If) and self.lines[node.lineno - 1][node.col_offset :].startswith("elif")

    def _add(self, node, operator: str, replacement: str):
        if NO_MUTATE in self.lines[node.lineno - 1]:
            return
        start = self.offsets[node.lineno - 1] + node.col_offset
        end = self.offsets[node.end_lineno - 1] + node.end_col_offset
        original = self.source[start:end].decode()
        if original == replacement or original.strip("()") == replacement.strip("()"):
            return
        function = ".".join(self.scope) or "<module>"
        key = (function, operator, original, replacement)
        occurrence = self.seen.get(key, 0)
        self.seen[key] = occurrence + 1
        self.found.append(
            Mutant(self.module, function, operator, node.lineno, start, end, original, replacement, occurrence)
        )


def _parenthesised(node: ast.AST) -> str:
    text = ast.unparse(node)
    return (
        text
        if isinstance(node, (ast.Constant, ast.Name, ast.Call, ast.Attribute, ast.Subscript))
        and not text.startswith("-")
        else f"({text})"
    )


def mutants_of(module: str, source: bytes) -> list[Mutant]:
    """Every mutant of a module's source, in source order; each one compiles."""
    collector = _Collector(module, source)
    collector.visit(ast.parse(source))
    valid = []
    for mutant in sorted(collector.found, key=lambda m: (m.start, m.operator, m.replacement)):
        try:
            compile(mutant.apply(source), module, "exec")
        except SyntaxError:
            continue
        valid.append(mutant)
    return valid
