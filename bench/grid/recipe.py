"""A cell's recipe (source, make() keywords as JSON, M) rebuilt into its Problem: the worker's way and the client's."""
import json


def rebuild(recipe, n, bases):
    """The Problem the recipe describes at n waypoints; `bases` keeps each recipe's built terrain (re-posed per N)."""
    base = bases.get(recipe)
    if base is None:
        from roverbench import problems

        source, params, m = recipe
        base = bases[recipe] = problems.make(source, n=n, m=m, **json.loads(params))
    return base if base.n == n else base.with_n(n)
