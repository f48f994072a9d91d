"""The ``main`` of every node of the graph: start one node, spin it, stop it cleanly.

Each package's console script (``ros2 run <package> <node>``) calls :func:`run_node` with
its node class.  Parameters the node refuses at start-up (a value out of range, of the
wrong type, a model file that is none) end the process with one line on the node's
logger -- ``[FATAL] [placing_node]: cannot start: top_k: expected >= 1, got 0`` --
and exit code 2, instead of a Python traceback; the traceback is logged at debug level
(``--ros-args --log-level <node>:=debug``).  What counts as a refusal is ``STARTUP_REFUSALS``:
``ValueError`` and ``TypeError`` (which the nodes' parameter checks raise) and rclpy's
parameter and name exceptions, so a bug that raises one of these during start-up is reported
the same way (its traceback at debug level); any other exception keeps its traceback.

**Stopping.**  SIGINT (Ctrl-C, ``ros2 launch``) and SIGTERM stop the node the same way:
no new callback starts, the callbacks already running or taken from the wait set finish
(a service being answered sends its answer, an action goal its result to a client that
asked for it before the stop, a message being processed is published), then the node is
destroyed and rclpy shut down, and the process exits with 0.  A second signal during that
wait ends the process at once (the operating system's default action).  A node with a
method ``on_stop_requested()`` is told first, from the main thread while its callbacks
may still run, so that it can answer at once the work that has not started (ilcrf_node
aborts the goals waiting for its sampler instead of computing them one after another).

rclpy's own signal handlers (``rclpy.init``'s default) are not installed, because with
them a stop loses work: they shut the context down inside the signal handler, before the
executor returns, and rclpy 7.1's ``Executor.shutdown`` does not wait for running
callbacks (its wait is skipped once ``_is_shutdown`` is set).  A callback in flight then
fails when it publishes ("publisher's context is invalid") or when it takes its message
after ``destroy_node`` ("cannot use Destroyable because destruction was requested",
printed as "The following exception was never retrieved").  So the spin here is
``MultiThreadedExecutor``'s, written with the public ``Executor.wait_for_ready_callbacks``
and a thread pool this module owns and can wait for.
"""
import os
import signal
import sys
import threading
import traceback
from concurrent import futures
from concurrent.futures import ThreadPoolExecutor

import rclpy
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              NameValidationException)
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.executors import (ExternalShutdownException, ShutdownException,
                             SingleThreadedExecutor, TimeoutException)
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions

#: What a node's ``__init__`` raises for start-up parameters it refuses.
STARTUP_REFUSALS = (ValueError, TypeError, InvalidParameterTypeException,
                    InvalidParameterValueException, NameValidationException)
#: Exit code of a node that refused its start-up parameters (as a command-line usage error).
EXIT_REFUSED = 2
#: The signals that stop a node cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def run_node(make_node, name, num_threads=2, args=None):
    """Run one node on ``num_threads`` executor threads until SIGINT, SIGTERM or shutdown.

    Parameters
    ----------
    make_node : callable
        ``() -> rclpy.node.Node``, the node class.
    name : str
        The node's name, for the start-up refusal's logger.
    num_threads : int
        Executor threads (callbacks that may run at the same time).
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (default: ``sys.argv``).

    Returns
    -------
    None
        On SIGINT or SIGTERM, once the running callbacks have finished.  Exits with 1 when
        the context is shut down from outside, and with ``EXIT_REFUSED`` (2) when
        ``make_node`` raises one of ``STARTUP_REFUSALS``.
    """
    signals = StopSignals()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = executor = None
    pool = ThreadPoolExecutor(max_workers=num_threads, thread_name_prefix=name)
    running = []
    try:
        try:
            node = make_node()
        except STARTUP_REFUSALS as exc:
            logger = rclpy.logging.get_logger(name)
            logger.debug(traceback.format_exc().rstrip())
            logger.fatal(f'cannot start: {exc}')
            sys.exit(EXIT_REFUSED)
        executor = SingleThreadedExecutor()  # its wait set; the callbacks run on `pool`
        executor.add_node(node)
        signals.wake_with(node.create_guard_condition(
            lambda: None, callback_group=MutuallyExclusiveCallbackGroup()))
        spin_until_stopped(executor, pool, signals.stop, running)
        notify_stop_requested(node)
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        # The callbacks running or taken finish with the node and the context still valid,
        # and so do the tasks they hand the executor (an action goal's result response).
        if executor is not None:
            finish_callbacks(executor, pool, running)
        pool.shutdown(wait=True)
        for task in running:
            if task.done() and task.exception() is not None:
                rclpy.logging.get_logger(name).error(
                    f'a callback failed while the node stopped: {task.exception()!r}')
        if executor is not None:
            executor.shutdown()
        if node is not None:
            signals.wake_with(None)  # its guard condition goes with the node
            node.destroy_node()
        rclpy.try_shutdown()
        signals.restore()


def spin_until_stopped(executor, pool, stop, running):
    """Execute the executor's ready callbacks on ``pool`` until ``stop`` is set.

    Parameters
    ----------
    executor : rclpy.executors.Executor
        Holds the node; only its wait set is used (``wait_for_ready_callbacks``), so callback
        groups keep their meaning: a mutually exclusive group runs one callback at a time.
    pool : concurrent.futures.ThreadPoolExecutor
        Runs the callbacks.
    stop : threading.Event
        The stop request.  Whoever sets it must also wake the wait set (a guard condition of
        the node: :class:`StopSignals` does both).
    running : list of rclpy.task.Task
        The callbacks handed to ``pool`` and not yet seen done; updated in place, so that the
        caller can look at the last ones after the stop.

    Raises
    ------
    ExternalShutdownException
        When the context is shut down from outside.
    Exception
        What a callback raised, as ``rclpy``'s executors re-raise it from ``spin()``.
    """
    while not stop.is_set():
        try:
            handler, _, _ = executor.wait_for_ready_callbacks()
        except ShutdownException:
            return
        except _rclpy.RCLError:
            # a wait set made after the shutdown: "the given context is not valid"
            if executor.context.ok():
                raise
            raise ExternalShutdownException() from None
        pool.submit(handler)
        running.append(handler)
        for task in [task for task in running if task.done()]:
            running.remove(task)
            task.result()  # re-raises the callback's exception


def notify_stop_requested(node):
    """Call ``node.on_stop_requested()`` if the node has one (see the module docstring).

    It runs once the spin has ended, before the running callbacks are waited for; what it
    raises is logged and does not stop them from finishing.
    """
    hook = getattr(node, 'on_stop_requested', None)
    if not callable(hook):
        return
    try:
        hook()
    except Exception as exc:  # noqa: BLE001 - the running callbacks must still finish
        node.get_logger().error(f'on_stop_requested failed: {exc!r}')


def finish_callbacks(executor, pool, running, poll_s=0.1):
    """After the stop: let the callbacks in ``running`` end, and run the tasks they create.

    A callback can leave work to the executor instead of doing it itself: an action goal's
    result is sent by a done callback of its result future, which rclpy schedules with
    ``Executor.create_task``.  Without this, a goal that finished during the stop was
    computed to its end but its client never got the result.  Only such tasks run
    (``wait_for_ready_callbacks`` over no node yields the executor's tasks and none of the
    node's entities): no new message, request or timer tick is taken.

    Parameters
    ----------
    executor : rclpy.executors.Executor
        The executor of :func:`spin_until_stopped`, not shut down yet.
    pool : concurrent.futures.ThreadPoolExecutor
        Runs the tasks, as it ran the callbacks.
    running : list of rclpy.task.Task
        The callbacks handed to ``pool``; the tasks run here are appended.
    poll_s : float, seconds
        How often to look whether the callbacks have ended.
    """
    submitted = {}  # task -> its future in `pool`
    while executor.context.ok():  # shut down from outside: no task can run any more
        # once all have ended, one look without waiting for a task the last one created
        ended = all(task.done() for task in running)
        try:
            handler, _, _ = executor.wait_for_ready_callbacks(
                timeout_sec=0 if ended else poll_s, nodes=[])
        except TimeoutException:
            if ended:
                return
            continue
        except (ShutdownException, ExternalShutdownException):
            return
        except _rclpy.RCLError:
            if executor.context.ok():
                raise
            return
        queued = submitted.get(handler)
        if queued is not None and not queued.done():
            # yielded again while it waits for a free thread: wait, do not spin
            futures.wait([queued], timeout=poll_s)
            continue
        submitted[handler] = pool.submit(handler)
        running.append(handler)


class StopSignals:
    """SIGINT and SIGTERM as a stop request: the first sets :attr:`stop`, a second one ends
    the process by the signal's default action.

    Python runs a signal handler only in the main thread and only between bytecodes, and the
    main thread waits inside rclpy's wait set, so the handler would run only when something
    else woke the wait.  So the signal's number is also written to a pipe
    (``signal.set_wakeup_fd``) that a watcher thread reads; it sets :attr:`stop` and triggers
    the node's guard condition given to :meth:`wake_with`, which wakes the wait at once.  The
    Python-level handler, which then runs in the main thread, counts the signals and gives
    the second one its default action.

    Must be made in the main thread.

    Attributes
    ----------
    stop : threading.Event
        Set by the first signal.
    """

    def __init__(self):
        self.stop = threading.Event()
        self._guard = None
        self._guard_lock = threading.Lock()  # the watcher never triggers a destroyed guard
        self._read, write = os.pipe()
        os.set_blocking(write, False)
        self._write = write
        self._received = 0
        self._handlers = {number: signal.signal(number, self._handle) for number in STOP_SIGNALS}
        self._wakeup = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        threading.Thread(target=self._watch, name='stop_signals', daemon=True).start()

    def wake_with(self, guard):
        """Trigger ``guard`` (an rclpy guard condition) when the stop is requested.

        ``None`` before the guard is destroyed: a signal that comes later (while the node is
        destroyed after an error) then triggers nothing ("Exception in thread stop_signals:
        cannot use Destroyable because destruction was requested" otherwise).
        """
        with self._guard_lock:
            self._guard = guard
            if guard is not None and self.stop.is_set():
                guard.trigger()

    def restore(self):
        """Give the signals back the handlers they had, and end the watcher thread."""
        signal.set_wakeup_fd(self._wakeup)
        for number, handler in self._handlers.items():
            signal.signal(number, handler)
        os.close(self._write)  # the watcher reads end-of-file and returns

    def _handle(self, signum, frame):
        self._received += 1
        self.stop.set()
        if self._received > 1:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)

    def _watch(self):
        with os.fdopen(self._read, 'rb', buffering=0) as pipe:
            while pipe.read(1):
                self.stop.set()
                with self._guard_lock:
                    if self._guard is not None:
                        self._guard.trigger()
