"""The studies of ``perifrac verify``, one module per example family of the paper's section 4.

Each study is ``run(ctx) -> list[Record]`` and writes its figures into ``ctx.figures``.
"""
