"""Shared FMI plumbing of the project's three FMUs: variable tables and the slave base class."""
from .variables import ParameterError, Variable, check_parameter
from .slave import TableSlave

__all__ = ["ParameterError", "Variable", "check_parameter", "TableSlave"]
