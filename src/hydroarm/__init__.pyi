# hydroarm's public names (lazy_loader reads this file: each is imported on first use)
from . import sensors as sensors
from . import sim as sim
from . import trajectory as trajectory
from .base_motion import BaseMotion as BaseMotion
from .base_motion import ConstantAcceleration as ConstantAcceleration
from .base_motion import ConstantVelocity as ConstantVelocity
from .base_motion import FixedBase as FixedBase
from .errors import DivergenceError as DivergenceError
from .errors import HydroarmError as HydroarmError
from .errors import InputError as InputError
from .errors import ModelError as ModelError
from .errors import NumericalError as NumericalError
from .errors import ScenarioError as ScenarioError
from .hydro import Environment as Environment
from .kinematics import com_positions as com_positions
from .kinematics import fk as fk
from .kinematics import jacobian as jacobian
from .kinematics import link_poses as link_poses
from .kinematics.ik import IKSolution as IKSolution
from .kinematics.ik import UnreachableError as UnreachableError
from .kinematics.ik import ik as ik
from .model import Model as Model
from .model import load_model as load_model
from .plant import HydroBreakdown as HydroBreakdown
from .plant import coriolis_matrix as coriolis_matrix
from .plant import forward_dynamics as forward_dynamics
from .plant import gravity_torque as gravity_torque
from .plant import hydro_breakdown as hydro_breakdown
from .plant import inverse_dynamics as inverse_dynamics
from .plant import inverse_dynamics_details as inverse_dynamics_details
from .plant import mass_matrix as mass_matrix
from .plant.handle import Dynamics as Dynamics

__version__: str

def export_urdf(model, path) -> None: ...
def load_scenario(name_or_path, overrides=None): ...
def simulate(scenario, progress=None): ...
