"""
Decorators that keep a node alive when one of its callbacks fails unexpectedly.

A node must never die of a bug in one callback (rclpy's executor would end
the spin). A method decorated here hands an unexpected exception to its
object's ``_internal_error(where, exception)``, which counts and logs it;
a service callback then answers success false with the reason. Imports no rclpy.
"""

import functools

__all__ = ['guarded', 'guarded_service']


def guarded(method):
    """Log and count an unexpected exception of a callback instead of ending the node."""
    @functools.wraps(method)
    def wrapper(self, *args):
        try:
            return method(self, *args)
        except Exception as e:
            self._internal_error(method.__name__, e)
    return wrapper


def guarded_service(method):
    """Answer a service call with success false when its callback fails unexpectedly."""
    @functools.wraps(method)
    def wrapper(self, request, response):
        try:
            return method(self, request, response)
        except Exception as e:
            self._internal_error(method.__name__, e)
            response.success = False
            response.message = 'internal error: %s' % (e,)
            return response
    return wrapper
