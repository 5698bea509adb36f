"""A campaign's runs on Dask workers: one run at a time per worker, a worker's death charged to its run only.

Dask's scheduler, given every run at once, retries a task whose worker died up to
`distributed.scheduler.allowed-failures` (3) times and charges the death to every task the worker held:
the running one and those queued behind it (two per single-thread worker with the default worker
saturation). Measured with an FMU that calls os._exit for some parameter values, 10 runs on 2
workers: each bad run killed 4 workers before its KilledWorker, and the good runs were computed 3 or 4
times each. `WorkerPool` hands out the runs itself instead: each worker holds one run at a time
(submitted with `workers=[address]`), so a worker that dies was running that run and nothing else.

The retry policy: a run whose worker died while running it goes to another worker once (a first death
need not be the run's doing: a SIGKILL from outside, the out-of-memory killer choosing that process,
a machine lost); a run whose second worker dies too is a failed row "worker process died", with each
worker's exit status or signal as its nanny reported it. So a bad parameter set kills two workers, at
most, and the campaign goes on. Dask's own retry never fires: a task pinned to a dead worker waits for
it, and the pool cancels it.

Every worker is checked before its first run (`system.campaign_remote.check_worker`): at the start, a
worker that cannot run the campaign (the project not installed, an FMU missing or of another build)
stops the campaign with a message naming the worker; a worker joining later is left out, with a
warning naming it.
"""
import logging
import math
import time as clock
from collections import deque
from contextlib import contextmanager

from system import interrupt
from system.archives import temporary_folder
from system.errors import UsageError

SCHEDULER_TIMEOUT = 5.0   # s for a --scheduler address to answer
UNGUARDED = ("If campaign() is called from a script, call it under `if __name__ == \"__main__\":`: Dask starts "
             "its worker processes by importing the main script, which must not start a campaign again.")
RETRIES = 1             # times a run goes to another worker after its worker died running it
POLL = 0.2              # s between looks at the workers and at Ctrl-C
WORKER_TIMEOUT = 60.0   # s without a usable worker before the campaign gives up
RESULT_TIMEOUT = 60.0   # s to fetch a finished run's row from its worker
EXIT_WAIT = 2.0         # s to wait for a nanny's word on how its worker died

_log = logging.getLogger("system.campaign")


@contextmanager
def connected(client, workers):
    """(client, whether its cluster is ours) for the block: a local cluster, a scheduler's address, or a Client.

    What the block opened is closed after it (our local cluster; the client of an address); a Client
    given is left open.
    """
    given = client
    client, cluster = connect(client, workers)
    try:
        yield client, cluster is not None
    finally:
        if cluster is not None:
            close(client, cluster)
        elif client is not given:
            client.close()


def connect(client, workers):
    """(client, own cluster or None): a local cluster, or the scheduler at `client`, answering in time."""
    from distributed import Client, LocalCluster
    if client is None:
        _refuse_in_bootstrapping_worker()
        import dask
        scratch = str(temporary_folder("system-dask-"))   # Dask's scratch space, removed at exit with ours
        try:
            with interrupt.ignored_by_children(), dask.config.set({"temporary-directory": scratch}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.ERROR, local_directory=scratch)
        except RuntimeError as err:
            raise UsageError(f"the local Dask cluster did not start ({err}). {UNGUARDED}") from None
        return Client(cluster), cluster
    if isinstance(client, str):
        try:
            return Client(client, timeout=SCHEDULER_TIMEOUT), None
        except (ValueError, TypeError) as err:
            raise UsageError(f"--scheduler {client!r} is not a Dask scheduler address such as tcp://HOST:8786 "
                             f"({err})") from None
        except (OSError, TimeoutError) as err:
            raise UsageError(f"--scheduler {client!r}: no Dask scheduler answered within {SCHEDULER_TIMEOUT:g} s "
                             f"({type(err).__name__}: {err})") from None
    return client, None


def _refuse_in_bootstrapping_worker():
    """A worker process importing the user's script must not start a cluster of its own."""
    import multiprocessing
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise UsageError(f"campaign() called while a worker process was starting. {UNGUARDED}")


def _silence_dask():
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def close(client, cluster):
    """Close our local cluster without Dask's complaints as its parts stop in turn.

    A worker busy with a cancelled run keeps sending heartbeats while the scheduler closes and logs
    "Failed to communicate with scheduler during heartbeat" with a traceback (seen under load after
    Ctrl-C): noise about a shutdown we asked for, silenced in the workers and here while it lasts.
    """
    dask_log = logging.getLogger("distributed")
    level = dask_log.level
    try:
        client.run(_silence_dask, on_error="ignore")
    except Exception:  # a worker that is gone already cannot complain either
        pass
    dask_log.setLevel(logging.CRITICAL)
    try:
        client.close()
        cluster.close()
    finally:
        dask_log.setLevel(level)


def prepare(client, own):
    """Ship `system.campaign_remote` by value and register its plugins; False if exit statuses will be unknown."""
    import cloudpickle
    from system import campaign_remote
    cloudpickle.register_pickle_by_value(campaign_remote)
    if own:     # our local cluster: a worker its nanny restarts ignores Ctrl-C like the first ones
        client.register_plugin(campaign_remote.IgnoreSigint())
    try:
        client.register_plugin(campaign_remote.ExitReporter())
    except Exception as err:  # a nanny without the plugin's needs only leaves deaths without their status
        _log.warning("Dask nannies refused the exit-status reporter (%s: %s): a dead worker's exit status will "
                     "be unknown", type(err).__name__, err)
        return False
    return True


class WorkerPool:
    """Runs handed to the workers of `client` one at a time each; `rows(runs)` yields a row per run.

    submit(run, address) -> Future of the run's row, pinned to that worker.
    failed(run, error) -> the failed row of a run that Dask could not run (its workers died, ...).
    fmus : [(instance, path, guid)] that every worker must hold (`campaign_remote.check_worker`).
    """

    def __init__(self, client, submit, failed, fmus, reports_exits=True):
        self.client, self.submit, self.failed, self.fmus = client, submit, failed, fmus
        self.reports_exits = reports_exits
        self.pending = deque()
        self.busy = {}          # address -> (run, future)
        self.checking = {}      # address -> future of its check
        self.usable = {}        # address -> {"host", "pid"}
        self.refused = {}       # address -> problem
        self.deaths = {}        # run -> [(address, pid)]
        self.ready = []         # rows made outside a completion (a run whose second worker died)
        self.stopped = False
        self.started = False    # past the check of the first workers
        self._looked = -math.inf
        self._usable_since = clock.monotonic()

    def start(self):
        """Wait for a worker and check every worker there; UsageError naming any that cannot run the campaign."""
        try:
            self.client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
        except TimeoutError:
            raise UsageError(f"no Dask worker joined the scheduler {self.client.scheduler.address} within "
                             f"{WORKER_TIMEOUT:g} s: start some (README, Campaigns: a cluster by hand)") from None
        self._look(force=True)
        while self.checking and not interrupt.requested():
            for future in self._wait(list(self.checking.values())):
                self._checked(future)
            self._look()        # a worker that died while checking leaves its check undone
        if self.refused:
            raise UsageError("Dask worker(s) cannot run this campaign:\n" + "\n".join(
                f"  - worker {address}: {problem}" for address, problem in self.refused.items()))
        self.started = True

    def rows(self, runs):
        """Yield the row of each run in `runs` as it finishes; stop early on Ctrl-C (`stopped`)."""
        self.pending.extend(runs)
        try:
            while (self.pending or self.busy or self.ready) and not interrupt.requested():
                yield from self._drain()
                self._look()
                self._assign()
                owners = {future.key: address for address, (_, future) in self.busy.items()}
                for future in self._wait([f for _, f in self.busy.values()] + list(self.checking.values())):
                    if future.key in owners:
                        self.ready.append(self._finished(owners[future.key], future))
                    else:
                        self._checked(future)
        finally:
            if self.pending or self.busy:
                self.stopped = True
                self.client.cancel([future for _, future in self.busy.values()])

    def _drain(self):
        while self.ready:
            row = self.ready.pop(0)
            if row is not None:
                yield row

    def _wait(self, futures):
        """The futures among `futures` done within POLL s (none if there are none to wait for)."""
        from distributed import wait
        if not futures:
            clock.sleep(POLL)
            return []
        try:
            return list(wait(futures, timeout=POLL, return_when="FIRST_COMPLETED").done)
        except TimeoutError:
            return []

    def _look(self, force=False):
        """Every POLL s: the workers gone (their run's death) and the workers new (their check)."""
        if not force and clock.monotonic() - self._looked < POLL:
            return
        self._looked = clock.monotonic()
        try:
            alive = set(self.client.scheduler_info(n_workers=-1)["workers"])
        except (OSError, TimeoutError) as err:
            raise UsageError(f"the Dask scheduler stopped answering ({type(err).__name__}: {err})") from None
        for address in [a for a in self.busy if a not in alive]:
            self._died(address)
        for table in (self.checking, self.usable):
            for address in [a for a in table if a not in alive]:
                del table[address]
        from system.campaign_remote import sent_by_value
        for address in alive - set(self.usable) - set(self.checking) - set(self.refused):
            self.checking[address] = self.client.submit(sent_by_value(), self.fmus, workers=[address],
                                                        allow_other_workers=False, pure=False)
        if self.usable or not self.pending:
            self._usable_since = clock.monotonic()
        elif clock.monotonic() - self._usable_since > WORKER_TIMEOUT:
            raise UsageError(f"no usable Dask worker for {WORKER_TIMEOUT:g} s (refused: {self.refused or 'none'})")

    def _assign(self):
        for address in self.usable:
            if address not in self.busy and self.pending:
                run = self.pending.popleft()
                self.busy[address] = (run, self.submit(run, address))

    def _checked(self, future):
        address = next(a for a, f in self.checking.items() if f.key == future.key)
        del self.checking[address]
        try:
            found = future.result(timeout=RESULT_TIMEOUT)
        except Exception as err:   # the worker died while checking: it is gone, a new one will come
            _log.info("worker %s: its check failed (%s: %s)", address, type(err).__name__, err)
            return
        finally:
            future.release()
        if found["problem"] is None:
            self.usable[address] = found
            return
        self.refused[address] = f"{found['problem']} (host {found['host']}, {found['python']})"
        if self.started:
            _log.warning("Dask worker %s cannot run this campaign, left out: %s", address, self.refused[address])

    def _finished(self, address, future):
        """The row of a run whose future is done, or None if the run goes to another worker."""
        from distributed import KilledWorker
        run, _ = self.busy.pop(address)
        if future.status == "finished":
            try:
                row = future.result(timeout=RESULT_TIMEOUT)
            except Exception:   # its worker died before the row left it: a death in the run's name
                return self._death(run, address)
            future.release()    # or Dask computes it again if that worker dies
            return row
        error = future.exception() if future.status == "error" else None
        if error is None or isinstance(error, KilledWorker):   # cancelled by Dask, or its allowed-failures is 0
            return self._death(run, address)
        return self.failed(run, f"Dask: {type(error).__name__}: {error}")

    def _died(self, address):
        run, future = self.busy.pop(address)
        future.cancel()
        self.ready.append(self._death(run, address))

    def _death(self, run, address):
        """Charge a worker's death to `run`: another worker once, then a failed row."""
        pid = self.usable.get(address, {}).get("pid")
        self.deaths.setdefault(run, []).append((address, pid))
        if len(self.deaths[run]) <= RETRIES:
            _log.warning("worker %s (pid %s) died running run %d (%s): the run goes to another worker",
                         address, pid, run, self._exit(pid))
            self.pending.appendleft(run)
            return None
        deaths = "; ".join(f"worker {a} (pid {p}) {self._exit(p)}" for a, p in self.deaths[run])
        _log.warning("run %d killed its worker %d times: recorded as failed", run, len(self.deaths[run]))
        return self.failed(run, f"worker process died running this run, {len(self.deaths[run])} times "
                                f"(the retry policy: README, Campaigns): {deaths}")

    def _exit(self, pid):
        """How the worker of `pid` ended, in the words of its nanny; 'exit status unknown' without one."""
        deadline = clock.monotonic() + (EXIT_WAIT if self.reports_exits and pid is not None else 0)
        from system.campaign_remote import EXITS
        while True:
            try:
                events = self.client.get_events(EXITS)
            except (OSError, TimeoutError):
                events = ()
            for _, event in events:
                if event.get("pid") == pid:
                    return event["exit"]
            if clock.monotonic() >= deadline:
                return "exit status unknown (no word from a nanny)"
            clock.sleep(0.05)
