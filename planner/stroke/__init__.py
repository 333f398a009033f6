"""The per-stroke NLP: the learned nets inside an IPOPT problem that picks tool angle, depth and feed.

The problem is built once per number of frames and reused for every stroke through
parameters; its cost is a sum of named terms and its constraints named objects, each switched,
tuned and reported on its own.
"""

from planner.stroke.constraints import (ClassifierMargin, DesignerLabelMargin, DomainDensity, ForceMargin, NoOvercut,
                                       RateLimits)
from planner.stroke.costs import (AngleRobustness, CycleTime, DesignerLabelPenalty, Disagreement, RemovalReward,
                                  Smoothness, Tracking)
from planner.stroke.problem import StrokeProblem, StrokeRequest, ToolBounds
from planner.stroke.result import StrokeSolution

__all__ = ["AngleRobustness", "ClassifierMargin", "DesignerLabelMargin", "DomainDensity", "ForceMargin", "NoOvercut", "RateLimits", "CycleTime", "Disagreement",
           "DesignerLabelPenalty", "RemovalReward", "Smoothness", "Tracking", "StrokeProblem", "StrokeRequest",
           "ToolBounds", "StrokeSolution"]
