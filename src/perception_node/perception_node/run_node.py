"""The ``main`` of every node of the graph: start one node, spin it, stop it cleanly.

Each package's console script (``ros2 run <package> <node>``) calls :func:`run_node` with
its node class.  Parameters the node refuses at start-up (a value out of range, of the
wrong type, a model file that is none) end the process with one line on the node's
logger -- ``[FATAL] [placing_node]: cannot start: top_k: expected int >= 1, got 0`` --
and exit code 2, instead of a Python traceback; the traceback is logged at debug level
(``--ros-args --log-level <node>:=debug``).  What counts as a refusal is ``STARTUP_REFUSALS``:
``ValueError`` and ``TypeError`` (which the nodes' parameter checks raise) and rclpy's
parameter and name exceptions, so a bug that raises one of these during start-up is reported
the same way (its traceback at debug level); any other exception keeps its traceback.
"""
import sys
import traceback

import rclpy
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              NameValidationException)
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor

#: What a node's ``__init__`` raises for start-up parameters it refuses.
STARTUP_REFUSALS = (ValueError, TypeError, InvalidParameterTypeException,
                    InvalidParameterValueException, NameValidationException)
#: Exit code of a node that refused its start-up parameters (as a command-line usage error).
EXIT_REFUSED = 2


def run_node(make_node, name, num_threads=2, args=None):
    """Run one node on a ``MultiThreadedExecutor`` until Ctrl-C or shutdown.

    Parameters
    ----------
    make_node : callable
        ``() -> rclpy.node.Node``, the node class.
    name : str
        The node's name, for the start-up refusal's logger.
    num_threads : int
        Executor threads.
    args : list of str, optional
        Command-line arguments for ``rclpy.init`` (default: ``sys.argv``).

    Returns
    -------
    None
        On Ctrl-C.  Exits with 1 when the context is shut down from outside, and with
        ``EXIT_REFUSED`` (2) when ``make_node`` raises one of ``STARTUP_REFUSALS``.
    """
    rclpy.init(args=args)
    node = executor = None
    try:
        try:
            node = make_node()
        except STARTUP_REFUSALS as exc:
            logger = rclpy.logging.get_logger(name)
            logger.debug(traceback.format_exc().rstrip())
            logger.fatal(f'cannot start: {exc}')
            sys.exit(EXIT_REFUSED)
        executor = MultiThreadedExecutor(num_threads=num_threads)
        executor.add_node(node)
        executor.spin()
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        try:
            if executor is not None:
                executor.shutdown()
            if node is not None:
                node.destroy_node()
        except KeyboardInterrupt:
            # The SIGINT that ended the spin can reach Python only now, once the executor has
            # returned (rclpy's handler shut the context down first): it is the same stop
            # request, not an error, so no traceback.
            pass
        finally:
            rclpy.try_shutdown()
