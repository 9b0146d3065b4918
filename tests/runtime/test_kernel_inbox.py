"""The kernel process's inbox: whole messages only, in order, and never more than its bound."""

import multiprocessing
import threading
import time

from controller.runtime.kernel.process import MAX_INBOX, _Receiver


def test_the_inbox_holds_whole_messages_in_order_and_pushes_back_beyond_its_bound():
    ours, theirs = multiprocessing.Pipe(duplex=True)
    big = bytes(200_000)                        # larger than the pipe's buffer
    count = MAX_INBOX + 100            # 100 x 2 kB beyond the bound: more than the pipe holds
    sent = []

    def service_side():
        for i in range(count):
            theirs.send(("cmd", i, "run_steps", {"blob": big if i == 0 else bytes(2000)}))
            sent.append(i)

    writer = threading.Thread(target=service_side, daemon=True)
    writer.start()
    inbox = _Receiver(ours).messages
    deadline = time.monotonic() + 10
    while len(inbox) < MAX_INBOX and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.2)
    assert len(inbox) == MAX_INBOX, "the receiver stops reading at its bound"
    assert len(sent) < count, "so the service side's sends wait on the pipe"
    got = []
    while len(got) < count and time.monotonic() < deadline:
        while inbox:
            got.append(inbox.popleft())
        time.sleep(0.001)
    assert [m[1] for m in got] == list(range(count))
    assert got[0][3]["blob"] == big, "a message larger than the pipe's buffer arrives whole"
    theirs.close()
    deadline = time.monotonic() + 5
    while not inbox and time.monotonic() < deadline:
        time.sleep(0.01)
    assert inbox.popleft() == ("shutdown",), "the service side gone: the kernel is told to stop"
