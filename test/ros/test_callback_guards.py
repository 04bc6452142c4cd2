"""A failing callback is counted and answered, not fatal (:mod:`.callback_guards`)."""

from types import SimpleNamespace

from escooter_stability.ros.callback_guards import guarded
from escooter_stability.ros.callback_guards import guarded_service


class Node:
    """Stand-in for a node: records what ``_internal_error`` gets."""

    def __init__(self):
        self.errors = []

    def _internal_error(self, where, error):
        self.errors.append((where, error))

    @guarded
    def on_message(self, value):
        return 10 / value

    @guarded_service
    def on_call(self, request, response):
        response.success, response.message = True, 'done %s' % (1 / request.x,)
        return response


def test_a_guarded_callback_returns_its_value_or_none_after_an_error():
    node = Node()
    assert node.on_message(4) == 2.5 and node.errors == []
    assert node.on_message(0) is None
    (where, error), = node.errors
    assert where == 'on_message' and isinstance(error, ZeroDivisionError)
    assert Node.on_message.__name__ == 'on_message'  # wraps keeps the name


def test_a_guarded_service_answers_success_false_with_the_reason():
    node = Node()
    response = node.on_call(SimpleNamespace(x=2), SimpleNamespace(success=None, message=''))
    assert (response.success, response.message) == (True, 'done 0.5')
    response = node.on_call(SimpleNamespace(x=0), SimpleNamespace(success=None, message=''))
    assert response.success is False
    assert response.message == 'internal error: division by zero'
    assert [where for where, _ in node.errors] == ['on_call']
