"""An unexpected exception in a callback is answered or logged, not raised into the executor.

rclpy Jazzy's executors re-raise a callback's exception from ``spin()``: the node process
ends (and a service client never gets an answer).  That holds for service, subscription,
timer and parameter callbacks alike (a parameter callback runs inside rclpy's own
``set_parameters`` service, which passes on anything but ``ParameterNotDeclaredException``).
The wrappers here turn such an exception (a bug, or an input nobody foresaw) into an answer
or a logged, dropped message, and log it with its traceback, so the node keeps running:

* :func:`guarded` for ``create_service``: ``success=False`` and ``internal error in ...``;
* :func:`guarded_callback` for ``create_subscription`` and ``create_timer``: the message
  (or timer tick) is dropped, the error logged at most once every few seconds per callback;
* :func:`guarded_parameters` for ``add_on_set_parameters_callback``: the change is refused
  with ``successful=False`` and ``internal error in set_parameters: ...``;
* :func:`guard_parameter_services` for rclpy's own ``set_parameters`` services, which end
  the node on a parameter value of no known type before any callback of the node runs.

The errors a callback already handles itself are untouched.  The module imports nothing of
ROS (the logger and the result type are handed in).  It is the one copy: every node of the
graph imports it from here (``from perception_node.callback_guard import ...``), and the
other packages list ``perception_node`` as an ``exec_depend``.
"""
import functools
import threading
import time
import traceback

#: ``rcl_interfaces/msg/ParameterType`` values (NOT_SET 0 to STRING_ARRAY 9).
PARAMETER_TYPES = range(0, 10)

def internal_error(response_type, service, exc, logger):
    """Log ``exc`` with its traceback and build the answer to the request that raised it.

    Parameters
    ----------
    response_type : type
        The service's Response (or an action's Result) class; it must have the fields
        ``success`` (bool) and ``message`` (string).
    service : str
        Name of the service, for the message and the log.
    exc : Exception
        The exception being handled (call this inside the ``except`` block).
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
        The node's logger.

    Returns
    -------
    answer : response_type
        A fresh one (nothing half-filled from before the error) with ``success=False`` and
        ``message`` naming the service and the exception.
    """
    logger.error(f'unexpected error in {service}:\n{traceback.format_exc().rstrip()}')
    answer = response_type()
    answer.success = False
    answer.message = (f'internal error in {service}: {type(exc).__name__}: {exc}; the node '
                      f'keeps serving (please report this with the request)')
    return answer


def guarded(callback, logger, service):
    """Wrap a service callback for ``Node.create_service``.

    Parameters
    ----------
    callback : callable, ``(request, response) -> response``
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
    service : str
        As for :func:`internal_error`.

    Returns
    -------
    serve : callable, ``(request, response) -> response``
        The callback's answer, or, for any ``Exception`` it raises, that of
        :func:`internal_error` (``KeyboardInterrupt`` and ``SystemExit`` still end the node).
    """
    @functools.wraps(callback)
    def serve(request, response):
        try:
            return callback(request, response)
        except Exception as exc:  # noqa: BLE001 - the executor would end the node
            return internal_error(type(response), service, exc, logger)
    return serve


def guarded_callback(callback, logger, name, every_s=5.0, clock=time.monotonic):
    """Wrap a subscription or timer callback: an exception drops the message, and is logged.

    The error is logged with its traceback at most once every ``every_s`` seconds for this
    callback, with the number of errors not shown since the last report, so that a stream of
    bad messages does not flood the log (errors after the last report are counted, and shown
    only with the next error).  The throttle is this wrapper's own: rclpy's
    ``throttle_duration_sec`` keys on the line that logs, which is the same line here for
    every callback of the node, so one callback's errors would hide another's.

    Parameters
    ----------
    callback : callable, ``(msg) -> None``, ``(msg, info) -> None`` or ``() -> None``
        A subscription's or a timer's callback.
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
        The node's logger.
    name : str
        What the callback serves (the topic, or ``'<what> timer'``), for the log.
    every_s : float, seconds
        Shortest time between two error reports of this callback.
    clock : callable, ``() -> float`` seconds
        Monotonic time source (a test passes its own).

    Returns
    -------
    run : callable
        Takes the callback's arguments (rclpy reads the callback's signature through
        ``functools.wraps``) and returns its result, or ``None`` when it raised an
        ``Exception`` (``KeyboardInterrupt`` and ``SystemExit`` still end the node).
    """
    lock = threading.Lock()
    last_report = -float('inf')
    not_shown = 0

    @functools.wraps(callback)
    def run(*args):
        nonlocal last_report, not_shown
        try:
            return callback(*args)
        except Exception:  # noqa: BLE001 - the executor would end the node
            with lock:
                now = clock()
                if now - last_report < every_s:
                    not_shown += 1
                    return None
                last_report, skipped, not_shown = now, not_shown, 0
            note = f' ({skipped} more since the last report)' if skipped else ''
            logger.error(f'unexpected error in {name}, dropped{note}:\n'
                         f'{traceback.format_exc().rstrip()}')
            return None
    return run


def guarded_parameters(callback, logger, result_type):
    """Wrap a callback for ``Node.add_on_set_parameters_callback``.

    Parameters
    ----------
    callback : callable, ``(list of rclpy.parameter.Parameter) -> SetParametersResult``
    logger : rclpy.impl.rcutils_logger.RcutilsLogger
        The node's logger.
    result_type : type
        ``rcl_interfaces.msg.SetParametersResult`` (fields ``successful``, ``reason``).

    Returns
    -------
    check : callable, ``(list of rclpy.parameter.Parameter) -> SetParametersResult``
        The callback's result, or, for any ``Exception`` it raises, the traceback logged and
        ``successful=False`` with ``reason`` naming the exception: rclpy then leaves every
        parameter at its value and answers the client.
    """
    @functools.wraps(callback)
    def check(parameters):
        try:
            return callback(parameters)
        except Exception as exc:  # noqa: BLE001 - the executor would end the node
            logger.error('unexpected error in set_parameters '
                         f'({", ".join(p.name for p in parameters)}):\n'
                         f'{traceback.format_exc().rstrip()}')
            return result_type(successful=False, reason=(
                f'internal error in set_parameters: {type(exc).__name__}: {exc}; no parameter '
                f'was changed (please report this with the parameters)'))
    return check


def guard_parameter_services(node, result_type):
    """Wrap ``node``'s ``set_parameters`` and ``set_parameters_atomically`` services.

    rclpy's ``ParameterService`` reads each parameter of a request with
    ``Parameter.from_parameter_msg`` and passes on every exception but
    ``ParameterNotDeclaredException``: a ``ParameterValue.type`` that is no parameter type
    (99, say) raises ``ValueError`` and ends the node without an answer.  Wrapped, such a
    parameter is refused (``successful=False``, the reason naming it and its type, a warning
    logged) before rclpy reads it, and any other exception of the service is answered
    ``internal error in ...`` with the error logged with its traceback.  ``set_parameters`` still sets one parameter after
    another, as rclpy does, so that the other parameters of the request get their own result;
    ``set_parameters_atomically`` changes no parameter.

    Parameters
    ----------
    node : rclpy.node.Node
        After ``Node.__init__`` (which creates the parameter services).
    result_type : type
        ``rcl_interfaces.msg.SetParametersResult``.

    Returns
    -------
    names : list of str
        The services wrapped (empty when the node was made without parameter services).
    """
    logger = node.get_logger()
    wrapped = []
    for service in node.services:
        name = service.service_name     # fully qualified: /<namespace>/<node>/set_parameters
        if name.rsplit('/', 1)[-1] in ('set_parameters', 'set_parameters_atomically'):
            service.callback = _answering(service.callback, logger, name, result_type)
            wrapped.append(name)
    return wrapped


def _answering(callback, logger, service, result_type):
    """``callback`` of a parameter service, answering what it raises (see above)."""
    def refusal(exc):
        logger.error(f'unexpected error in {service}:\n{traceback.format_exc().rstrip()}')
        return result_type(successful=False, reason=(
            f'internal error in {service}: {type(exc).__name__}: {exc}; not changed (please '
            f'report this with the request)'))

    def untyped(parameters):
        """A refusal naming the first parameter of no known value type, else None."""
        for p in parameters:
            if not PARAMETER_TYPES.start <= p.value.type < PARAMETER_TYPES.stop:
                logger.warning(f'{service}: refused {p.name!r}, value type {p.value.type}')
                return result_type(successful=False, reason=(
                    f'{p.name}: value type {p.value.type} is no rcl_interfaces/ParameterType '
                    f'({PARAMETER_TYPES.start}-{PARAMETER_TYPES.stop - 1}); not changed'))
        return None

    @functools.wraps(callback)
    def serve(request, response):
        if not hasattr(response, 'results'):     # SetParametersAtomically: all or none
            answer = type(response)()
            answer.result = untyped(request.parameters)
            if answer.result is not None:
                return answer
            try:
                return callback(request, response)
            except Exception as exc:  # noqa: BLE001 - the executor would end the node
                answer.result = refusal(exc)
                return answer
        for parameter in request.parameters:     # SetParameters: one after another
            result = untyped([parameter])
            if result is None:
                try:
                    result = callback(type(request)(parameters=[parameter]),
                                      type(response)()).results[0]
                except Exception as exc:  # noqa: BLE001 - the executor would end the node
                    result = refusal(exc)
            response.results.append(result)
        return response
    return serve
