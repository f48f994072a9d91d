"""An unexpected exception in a service callback is answered, not raised into the executor.

rclpy Jazzy's executors re-raise a service callback's exception from ``spin()``: the node
process ends and the client never gets an answer.  :func:`guarded` turns such an exception
(a bug, or an input nobody foresaw) into ``success=False`` with a message, and logs it with
its traceback, so the node keeps serving.  The errors a callback already answers itself are
untouched.  ilcrf_node, perception_node, placing_node and anticipation_node each hold this
module, the same to the letter (ament_python packages share no Python package); sim_bridge,
which depends on perception_node already, uses perception_node's.
"""
import functools
import traceback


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
