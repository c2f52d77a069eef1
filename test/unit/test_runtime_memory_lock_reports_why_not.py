"""runtime.memory_lock: mlockall with the on-fault flags; a refusal (the memory-lock limit, no
privilege) is a reason that says what to raise, never an exception."""

import ctypes
import errno

from ddarm_idic.runtime.memory_lock import (MCL_CURRENT, MCL_FUTURE, MCL_ONFAULT, describe_locked,
                                            locked_kb,
                                            lock_memory)


class FakeLibc:
    def __init__(self, code=0):
        self.code, self.flags = code, []

    def mlockall(self, flags):
        self.flags.append(flags)
        if self.code:
            ctypes.set_errno(self.code)
            return -1
        return 0


def test_locked_with_the_on_fault_flags():
    libc = FakeLibc()
    assert lock_memory(libc=libc) is None
    assert libc.flags == [MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT] == [7]


def test_the_limit_refused_says_what_to_raise():
    for code in (errno.ENOMEM, errno.EPERM):
        why = lock_memory(libc=FakeLibc(code))
        assert why.startswith(f"mlockall failed ({errno.errorcode[code]}")
        assert "ulimit -l" in why and "CAP_IPC_LOCK" in why


def test_another_failure_is_named():
    why = lock_memory(libc=FakeLibc(errno.EINVAL))
    assert why.startswith("mlockall failed (EINVAL") and "ulimit" not in why


def test_no_libc_symbol_is_a_reason():
    assert "not available" in lock_memory(libc=object())


def test_locked_kb_reads_this_process():
    assert locked_kb() is not None and locked_kb() >= 0
    assert locked_kb(10 ** 9) is None  # no such process


def test_describe_locked_names_mapped_and_resident():
    text = describe_locked()
    assert text.endswith(" MB resident") and "MB of mappings locked (on fault)" in text
