"""The session's single-robot Trace and the rollout's BatchTrace name the same records (rollout.RECORDS), in
the same order, with the same types and fill values; only the batch axis differs (and Trace's optional
readings, which only a trace read back has)."""

import dataclasses

from wisardq.loop.rollout import RECORDS, BatchTrace
from wisardq.loop.session import Trace


def test_trace_and_batch_trace_hold_the_records_in_their_order():
    names = list(RECORDS)
    # Trace adds one optional field after them: the raw readings of a --trace read back (the rollout keeps none)
    assert [f.name for f in dataclasses.fields(Trace)] == [*names, "readings"]
    assert Trace.empty(4).readings is None
    assert list(BatchTrace._fields) == names  # a named tuple: the kernels take it as it is
    one, batch = Trace.empty(4), BatchTrace.empty(2, 4)
    for name, record in RECORDS.items():
        a, b = getattr(one, name), getattr(batch, name)
        assert a.dtype == b.dtype == record.dtype and a.shape == b.shape[1:], name
        assert (a == record.fill).all() and (b == record.fill).all(), name
