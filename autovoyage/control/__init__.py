"""Control: gains of the backstepping and PID laws and of the observer (laws in symbolic/)."""

from autovoyage.control.gains import BacksteppingGains as BacksteppingGains
from autovoyage.control.gains import ObserverGains as ObserverGains
from autovoyage.control.gains import PIDGains as PIDGains
from autovoyage.control.gains import read_gains as read_gains
from autovoyage.control.gains import write_gains as write_gains

__all__ = ["BacksteppingGains", "ObserverGains", "PIDGains", "read_gains", "write_gains"]
