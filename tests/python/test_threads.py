"""The render releases the GIL, and Ctrl-C (KeyboardInterrupt) stops it."""
import _thread
import signal
import threading
import time

import pytest


def test_python_threads_run_while_rendering(showcase):
    count = 0
    stop = threading.Event()

    def spin():
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    renders = 0
    try:
        time.sleep(0.05)
        before = count
        start = time.monotonic()
        # Renders back to back until 0.3 s have passed, however fast the
        # machine renders one.
        while time.monotonic() - start < 0.3:
            showcase.render(width=480, spp=8)
            renders += 1
        seconds = time.monotonic() - start
        during = count - before
    finally:
        stop.set()
        t.join()
    # Holding the GIL would freeze the thread during each render (it could
    # step once or twice between two renders); released, it steps every
    # ~1 ms.
    assert during >= 0.2 * seconds * 1000 * 0.1, (during, seconds, renders)
    assert during >= 20 + 3 * renders, (during, seconds, renders)


@pytest.fixture
def python_handles_sigint():
    """Python's own SIGINT handler, for the test's Ctrl-C: a process
    started in the background by a non-interactive shell inherits SIGINT
    ignored, and then `_thread.interrupt_main` does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_keyboard_interrupt_stops_a_large_render(showcase, python_handles_sigint):
    started = threading.Event()
    interrupted_at = []

    def interrupt():
        started.wait(30)
        time.sleep(0.2)
        interrupted_at.append(time.monotonic())
        _thread.interrupt_main()

    def progress(fraction):
        started.set()

    timer = threading.Thread(target=interrupt)
    timer.start()
    # 4000×3000 at 16 spp takes minutes on this machine; stopped, well under a second.
    with pytest.raises(KeyboardInterrupt):
        showcase.render(width=4000, height=3000, spp=16, progress=progress)
    stopped_after = time.monotonic() - interrupted_at[0]
    timer.join()
    assert stopped_after < 2.0, f"the render went on for {stopped_after:.2f} s after Ctrl-C"
    # The scene is still usable afterwards.
    assert showcase.render(width=16).array.shape == (9, 16, 4)
