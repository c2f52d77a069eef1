"""Every core module with a compiled kernel (``@jit`` or ``@kernel(...)``) is in
``small_linalg.COMPILED_MODULES``, whose text keys numba's on-disk cache: a kernel in a module
left out would keep stale machine code after an edit to a function it calls."""

import ast

from conftest import REPO

from ddarm_idic.core.small_linalg import COMPILED_MODULES

CORE = REPO / "ddarm_idic" / "core"


def decorated_with_a_kernel(path) -> bool:
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.FunctionDef):
            for decorator in node.decorator_list:
                target = decorator.func if isinstance(decorator, ast.Call) else decorator
                if isinstance(target, ast.Name) and target.id in ("jit", "kernel"):
                    return True
    return False


def test_compiled_modules_are_the_modules_with_kernels():
    with_kernels = {
        path.relative_to(CORE).with_suffix("").as_posix()
        for path in CORE.rglob("*.py") if decorated_with_a_kernel(path)
    }
    assert len(with_kernels) >= 5  # the walk sees the kernels (idic_terms, laws/idic, ...)
    assert with_kernels == set(COMPILED_MODULES)
