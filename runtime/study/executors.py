"""Where a study's trials run: in this process, in local worker processes, or on a Dask cluster.

`make_executor` checks its arguments and `start` connects (a Dask scheduler) before the study
writes anything; `map` takes a picklable function and a list of argument tuples and yields
results as they finish (in any order: results carry their own ids, so order never matters).
`run_emitting` runs jobs whose function emits items as it goes (`fn(*args, emit=...)`: a batch of
trials in lock-step emits each trial's row as that trial ends) and hands each item to this
process's `emit` as it arrives: inline at once, from worker processes through a queue, from Dask
when the job ends. `workers` says how many jobs run at once, which sets a study's batches.

Local workers die with the study. Each is started with an initializer that, on Linux, asks the
kernel for SIGKILL when its parent dies (`prctl(PR_SET_PDEATHSIG)`, through ctypes), and
elsewhere (macOS has no such call) starts a thread that polls `os.getppid()` and exits when the
parent is gone. The pool is forked on Linux, so the parent of each worker is the study process
itself (a forkserver would be the parent instead), and it is forked from the main thread, whose
exit is what PR_SET_PDEATHSIG watches. When the study stops early (Ctrl-C, SIGTERM, an error),
it terminates its workers rather than waiting for their trials.

A `SideProcess` is one more such worker, forked before the pool, for work that runs beside the
trials as it comes up (the report's figures): jobs go to it one at a time and their results wait
there, by key, until asked for.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import ctypes.util
import multiprocessing
import os
import pickle
import queue
import signal
import socket
import sys
import threading
import time
import traceback
from typing import Callable, Iterator

from proactive_hri.config.errors import InputError, ProactiveError

PR_SET_PDEATHSIG = 1  # linux/prctl.h


class ExecutorError(InputError):
    """The executor cannot be used (no Dask, an unreachable scheduler, a bad worker count)."""


def cpu_count() -> int:
    """CPUs this process may run on (the affinity mask where there is one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0)) or 1
    return os.cpu_count() or 1


# ---------------------------------------------------------------- worker processes


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
        args = (ctypes.c_ulong(int(signal.SIGKILL)), ctypes.c_ulong(0), ctypes.c_ulong(0), ctypes.c_ulong(0))
        if libc.prctl(ctypes.c_int(PR_SET_PDEATHSIG), *args) == 0:
            if os.getppid() != parent:  # it died before the request took effect
                os._exit(1)
            return

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


_EMITTED = None  # in a worker process: the queue its jobs' items go to


def _worker_init(parent: int, emitted=None) -> None:
    """Worker initializer. Ctrl-C signals the whole process group; the parent stops the study and
    keeps what finished (in a worker the interrupt could land anywhere, even in a library's
    finalizer, which prints a traceback it cannot stop). SIGTERM gets its default action back
    (a forked worker inherits the study's handler)."""
    global _EMITTED
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(parent)
    _EMITTED = emitted


def _context():
    return multiprocessing.get_context("fork") if sys.platform.startswith("linux") else None


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for process in processes:
        process.terminate()
    for process in processes:
        process.join(2.0)


def run_inline(fn: Callable, jobs: list[tuple]) -> Iterator:
    for args in jobs:
        yield fn(*args)


def run_processes(fn: Callable, jobs: list[tuple], workers: int) -> Iterator:
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=_context(), initializer=_worker_init,
                                  initargs=(os.getpid(),))
    futures = [pool.submit(fn, *args) for args in jobs]
    try:
        for future in cf.as_completed(futures):
            yield future.result()
    except BaseException:  # interrupted, or a worker failed: their trials are not finished, stop them
        # No future.cancel(): the pool's manager thread fails every pending future once its workers
        # are gone, and a cancelled one makes it raise (CPython 3.11).
        _terminate(pool)
        pool.shutdown()  # the manager thread ends at once without workers; joined, it cannot race the exit
        raise
    pool.shutdown()


_JOB_DONE = "job done"  # what a worker's job puts on the queue after its last item


def _emitting_job(fn: Callable, *args) -> None:
    """A job in a worker process: its items go to the queue as they come, then a mark."""
    fn(*args, emit=_EMITTED.put)
    _EMITTED.put(_JOB_DONE)


def _listing_job(fn: Callable, *args) -> list:
    """A job where no queue reaches (a Dask worker): its items, returned when it ends."""
    items: list = []
    fn(*args, emit=items.append)
    return items


def emit_from_processes(fn: Callable, jobs: list[tuple], workers: int, emit: Callable) -> None:
    """`jobs` in worker processes; every item they emit reaches `emit` here as it arrives. A job
    that raises (or a worker that dies) stops the rest, as `run_processes` does."""
    context = _context() or multiprocessing.get_context()
    emitted = context.Queue()
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init,
                                  initargs=(os.getpid(), emitted))
    futures = [pool.submit(_emitting_job, fn, *args) for args in jobs]
    try:
        finished = 0
        while finished < len(jobs):  # a job's items reach the queue before its mark: none is lost
            try:
                item = emitted.get(timeout=0.2)
            except queue.Empty:
                for future in futures:
                    if future.done() and future.exception() is not None:
                        raise future.exception()
                continue
            if isinstance(item, str) and item == _JOB_DONE:
                finished += 1
            else:
                emit(item)
    except BaseException:  # interrupted, or a worker failed: their trials are not finished, stop them
        _terminate(pool)
        pool.shutdown()
        raise
    pool.shutdown()


class SideProcessError(ProactiveError):
    """The side process or one of its jobs died, or a job raised something that cannot be sent back."""


class _Results:
    """Where a side process's jobs send their results: a pipe and a lock shared by every process
    that writes to it. Sending holds no thread (a queue's feeder thread would make the next fork
    unsafe) and waits while the pipe is full, until the parent reads."""

    def __init__(self, context):
        self.reader, self.writer = context.Pipe(duplex=False)
        self.lock = context.Lock()

    def send(self, key, value, error) -> None:
        try:
            data = pickle.dumps((key, value, error))
        except Exception as exc:  # noqa: BLE001 - an unpicklable result or exception, as text
            data = pickle.dumps((key, None, SideProcessError("".join(traceback.format_exception(error or exc)))))
        with self.lock:
            self.writer.send_bytes(data)


def _side_job(results: _Results, key, fn: Callable, args: tuple) -> None:
    """One job of a side process: its result, or the exception it raised, sent back under its key."""
    try:
        value = fn(*args)
    except Exception as exc:  # noqa: BLE001 - raised again in the parent, by `result`
        results.send(key, None, exc)
    else:
        results.send(key, value, None)


def _side_loop(parent: int, jobs, results: _Results, warm: Callable | None) -> None:
    """A side process: set up as a pool worker, warmed, then each job run until the parent is done
    with it. On Linux each job runs in a fork of this warm process, so jobs handed over together
    run side by side (this process starts no threads, so it forks safely); elsewhere one by one."""
    _worker_init(parent)
    if warm is not None:
        try:
            warm()
        except Exception:  # noqa: BLE001 - the jobs that need it raise the same, and say so
            pass
    running: dict[int, object] = {}  # pid of a job's fork: its key
    while True:
        try:
            job = jobs.get(timeout=0.2)
        except queue.Empty:
            _reap(running, results)
            continue
        if job is None:
            break
        key, fn, args = job
        if not sys.platform.startswith("linux"):
            _side_job(results, key, fn, args)
            continue
        pid = os.fork()
        if pid == 0:
            _worker_init(os.getppid())  # the death signal is not inherited: it dies with this process
            _side_job(results, key, fn, args)
            os._exit(0)
        running[pid] = key
        _reap(running, results)
    while running:  # the parent is done: wait for the jobs still running (their CPU counts as this process's)
        _reap(running, results, block=True)


def _reap(running: dict, results: _Results, block: bool = False) -> None:
    """Collect the jobs that ended; one that died without its result gets an error instead."""
    while running:
        pid, status = os.waitpid(-1, 0 if block else os.WNOHANG)
        if pid == 0:
            return
        key = running.pop(pid, None)
        if key is not None and os.waitstatus_to_exitcode(status) != 0:
            results.send(key, None, SideProcessError(f"the side process's job {key!r} died "
                                                     f"(exit code {os.waitstatus_to_exitcode(status)})"))


class SideProcess:
    """One worker process beside a study's pool, running jobs as they are handed over:
    `submit(key, fn, *args)` returns at once, `result(key)` waits for that job. `warm` runs in it
    first (an import the jobs need, paid while the pool starts). Start it before the pool, while
    this process has no threads yet; like the pool's workers it dies with the study and leaves
    Ctrl-C to it."""

    def __init__(self, warm: Callable | None = None):
        context = _context() or multiprocessing.get_context()
        self._jobs, self._results = context.Queue(), _Results(context)
        self._process = context.Process(target=_side_loop, args=(os.getpid(), self._jobs, self._results, warm),
                                        name="side-process", daemon=True)
        self._done: dict = {}
        self._asked: set = set()  # keys submitted

    def start(self) -> None:
        self._process.start()

    def submit(self, key, fn: Callable, *args) -> None:
        self._done.pop(key, None)
        self._asked.add(key)
        self._jobs.put((key, fn, args))

    def result(self, key):
        reader = self._results.reader
        while key not in self._done:
            if not reader.poll(0.2):
                if not self._process.is_alive() and not reader.poll(0):
                    raise SideProcessError(f"the side process ended (exit code {self._process.exitcode})")
                continue
            got, value, error = pickle.loads(reader.recv_bytes())
            self._done[got] = (value, error)
        value, error = self._done[key]
        if error is not None:
            raise error
        return value

    def close(self) -> None:
        """Once every job's result is in, the process ends by itself; else it is terminated."""
        if self._process.is_alive() and self._asked <= self._done.keys():
            self._jobs.put(None)
            self._process.join(5.0)
        if self._process.is_alive():
            self._process.terminate()
        if self._process.pid is not None:
            self._process.join()
        self._jobs.cancel_join_thread()  # jobs it never took need not reach it
        self._jobs.close()
        self._results.reader.close()
        self._results.writer.close()


# ---------------------------------------------------------------- executors


class Executor:
    """Runs a study's jobs; `start` before anything is written, `close` when done."""

    workers = 1

    def start(self) -> None:
        pass

    def map(self, fn: Callable, jobs: list[tuple]) -> Iterator:
        return run_inline(fn, jobs)

    def run_emitting(self, fn: Callable, jobs: list[tuple], emit: Callable) -> None:
        for args in jobs:
            fn(*args, emit=emit)

    def close(self) -> None:
        pass


class Processes(Executor):
    def __init__(self, workers: int):
        self.workers = workers

    def map(self, fn: Callable, jobs: list[tuple]) -> Iterator:
        workers = min(self.workers, len(jobs))
        return run_processes(fn, jobs, workers) if workers > 1 else run_inline(fn, jobs)

    def run_emitting(self, fn: Callable, jobs: list[tuple], emit: Callable) -> None:
        workers = min(self.workers, len(jobs))
        if workers > 1:
            emit_from_processes(fn, jobs, workers, emit)
        else:
            super().run_emitting(fn, jobs, emit)


PROBE_SECONDS = 3.0  # a scheduler answers its identity in milliseconds; a silent server never does
# what another server's bytes read as Dask's messages raise: frame lengths that ask for exabytes, or no unpacking
GARBLED = (MemoryError, ValueError, TypeError, KeyError, IndexError)


def probe_scheduler(address: str, timeout: float) -> None:
    """`address` is a Dask scheduler's, and one answers there, within `timeout` seconds in all; else an
    ExecutorError. (Client's own timeout bounds the connection, not the handshake: a server that
    accepts and says nothing would hold it for good.)"""
    import asyncio  # Dask only with --executor dask

    from distributed.comm import connect
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        host_port = parse_host_port(location) if scheme in ("tcp", "tls") else None
    except (ValueError, TypeError) as exc:
        raise ExecutorError(f"--scheduler {address!r}: not a scheduler address, e.g. tcp://127.0.0.1:8786 ({exc})") from None
    if host_port is not None:  # nothing listening is told apart from a listener that never answers
        try:
            socket.create_connection(host_port, timeout=timeout).close()
        except OSError as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler at {address!r}: {exc.strerror or exc}") from None

    class Silent(Exception):
        """Connected, and no answer within the timeout."""

    class Garbled(Exception):
        """Connected, and the answer is no Dask message (another server's bytes read as one)."""

    async def identity():
        try:  # connect's own timeout does not bound its handshake: a silent listener holds it
            comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        except (asyncio.TimeoutError, TimeoutError):
            raise Silent from None
        except GARBLED as exc:  # connect's handshake reads the server's first bytes as Dask's
            raise Garbled(type(exc).__name__) from None
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
            return await asyncio.wait_for(comm.read(), timeout)
        except (asyncio.TimeoutError, TimeoutError):
            raise Silent from None
        except GARBLED as exc:
            raise Garbled(type(exc).__name__) from None
        finally:
            comm.abort()

    try:
        answer = asyncio.run(identity())
    except Silent:
        raise ExecutorError(f"--scheduler {address!r}: no Dask scheduler answered within {timeout:g} s "
                            "(is something else listening there?)") from None
    except Garbled:
        raise ExecutorError(f"--scheduler {address!r}: the server there is not a Dask scheduler "
                            "(its answer is no Dask message)") from None
    except Exception as exc:  # noqa: BLE001 - refused, reset, unreadable: one line for every way it fails
        raise ExecutorError(f"cannot reach the Dask scheduler at {address!r}: {exc}") from None
    if not isinstance(answer, dict) or answer.get("type") != "Scheduler":
        raise ExecutorError(f"--scheduler {address!r}: the server there is not a Dask scheduler")


class Dask(Executor):
    def __init__(self, scheduler: str, timeout: float = 10.0):
        self.scheduler = scheduler
        self.timeout = timeout
        self.client = None

    def start(self) -> None:
        try:
            from distributed import Client  # Dask only with --executor dask
        except ImportError:
            raise ExecutorError("the dask executor needs the dask extra: pip install 'proactive-hri[dask]'") from None
        probe_scheduler(self.scheduler, min(self.timeout, PROBE_SECONDS))
        try:
            self.client = Client(self.scheduler, timeout=self.timeout)
        except (OSError, TimeoutError) as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler at {self.scheduler!r}: {exc}") from None
        threads = sum(w.get("nthreads", 1) for w in self.client.scheduler_info().get("workers", {}).values())
        self.workers = max(1, threads)  # how many batches the study cuts its trials into: two per thread

    def map(self, fn: Callable, jobs: list[tuple]) -> Iterator:
        from distributed import as_completed  # Dask only with --executor dask

        futures = [self.client.submit(fn, *args, pure=False) for args in jobs]
        try:
            for future in as_completed(futures):
                yield future.result()
        except BaseException:
            self.client.cancel(futures)
            raise

    def run_emitting(self, fn: Callable, jobs: list[tuple], emit: Callable) -> None:
        for items in self.map(_listing_job, [(fn, *args) for args in jobs]):
            for item in items:
                emit(item)

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None


def make_executor(kind: str, workers: int, scheduler: str | None, trials: int) -> Executor:
    """The executor asked for, its arguments checked; local workers capped at `trials`."""
    if workers < 1:
        raise ExecutorError(f"--workers must be >= 1, got {workers}")
    if kind == "process":
        return Processes(min(workers, max(trials, 1)))
    if kind == "dask":
        if not scheduler:
            raise ExecutorError("--executor dask needs --scheduler ADDRESS (e.g. tcp://127.0.0.1:8786)")
        return Dask(scheduler)
    raise ExecutorError(f"unknown executor {kind!r} (process or dask)")
