"""Expressions: numbers, variables, DI[n], ON/OFF, operators by precedence, functions.

A mixin of the parser (:class:`controller.language.parser._Parser`): ``self.expr(cursor)``
parses one expression from the current line's tokens.
"""

from __future__ import annotations

from controller.language import nodes as n
from controller.language.lexer import NAME, NUMBER, OP
from controller.language.limits import MAX_EXPR_DEPTH
from controller.language.syntax import COMPARE, FUNCTIONS, KEYWORDS, PRECEDENCE, Cursor


class ExpressionParser:
    def expr(self, cur: Cursor, depth: int = 0) -> n.Expr:
        return self.climb(cur, 1, depth)

    def climb(self, cur: Cursor, min_prec: int, depth: int) -> n.Expr:
        """Precedence climbing over :data:`PRECEDENCE`; ``depth`` counts nesting (parentheses,
        signs, NOT, function calls, the right operand of an operator), which is limited so that
        no input exhausts the stack. A chain of operators (``1 + 2 + 3 ...``) is built by the
        loop, not by recursion: it nests one level, however long, and grows to the left."""
        if depth > MAX_EXPR_DEPTH:
            raise cur.fail(f"expression nested deeper than {MAX_EXPR_DEPTH} levels: split it "
                           "with a VAR")
        left = self.unary(cur, depth)
        tokens = cur.tokens
        while cur.pos < len(tokens):
            tok = tokens[cur.pos]
            prec = PRECEDENCE.get(tok.upper) if tok.kind != NUMBER else None
            if prec is None or prec < min_prec:
                return left
            cur.pos += 1
            right = self.climb(cur, prec + 1, depth + 1)
            left = n.Binary(tok.line, tok.column, tok.upper, left, right)
            if prec == COMPARE and cur.pos < len(tokens) and \
                    PRECEDENCE.get(tokens[cur.pos].upper) == COMPARE:
                raise cur.fail("comparisons do not chain: join them with AND")
        return left

    def unary(self, cur: Cursor, depth: int) -> n.Expr:
        tok = cur.peek()
        if tok is not None and tok.kind != NUMBER and tok.upper in ("-", "NOT"):
            cur.next()
            if depth + 1 > MAX_EXPR_DEPTH:
                raise cur.fail(f"expression nested deeper than {MAX_EXPR_DEPTH} levels: split "
                               "it with a VAR")
            operand = self.unary(cur, depth + 1) if tok.upper == "-" else \
                self.climb(cur, COMPARE, depth + 1)
            return n.Unary(tok.line, tok.column, tok.upper, operand)
        return self.primary(cur, depth)

    def primary(self, cur: Cursor, depth: int) -> n.Expr:
        tok = cur.peek()
        if tok is None:
            raise cur.fail("expected a value, found the end of the line")
        if tok.kind == NUMBER:
            cur.next()
            return n.Number(tok.line, tok.column, tok.value, tok.unit)
        if tok.kind == OP and tok.text == "(":
            cur.next()
            inner = self.expr(cur, depth + 1)
            cur.expect_op(")", "to close the '('")
            return inner
        if tok.kind != NAME:
            raise cur.fail(f"expected a value, found '{tok.text}'")
        cur.next()
        word = tok.upper
        if word in ("ON", "TRUE", "OFF", "FALSE"):
            return n.Bool(tok.line, tok.column, word in ("ON", "TRUE"))
        if word == "DI":
            cur.expect_op("[", "after DI, as in DI[1]")
            index = self.expr(cur, depth + 1)
            cur.expect_op("]", "to close DI[...]")
            return n.Input(tok.line, tok.column, index)
        if word == "DO":
            raise cur.fail("DO[...] is an output: SET it with SET DO[n]=ON; conditions read "
                           "inputs DI[n]", tok.column)
        if word in FUNCTIONS:
            cur.expect_op("(", f"after {word}, as in {word}(x)")
            args = [self.expr(cur, depth + 1)]
            while cur.is_op(","):
                cur.next()
                args.append(self.expr(cur, depth + 1))
            cur.expect_op(")", f"to close {word}(...)")
            if len(args) != FUNCTIONS[word]:
                raise cur.fail(f"{word} takes {FUNCTIONS[word]} value(s), got {len(args)}",
                               tok.column)
            return n.Function(tok.line, tok.column, word, args)
        if word == "TIMEDOUT":
            return n.Name(tok.line, tok.column, word, tok.text)
        if word in KEYWORDS:
            raise cur.fail(f"expected a value, found the keyword {word}", tok.column)
        return n.Name(tok.line, tok.column, word, tok.text)
