"""Checks shared by the command-line tests."""


def one_line(err: str) -> str:
    """The single line of ``err`` (fails when there are more, or a traceback)."""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def tree(directory) -> dict:
    """Every file under ``directory`` with its bytes (to show that a refusal changed nothing)."""
    if not directory.exists():
        return {}
    return {p.relative_to(directory): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}
