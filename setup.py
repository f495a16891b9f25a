## ! DO NOT MANUALLY INVOKE THIS setup.py, USE CATKIN INSTEAD
## (catkin_python_setup() in CMakeLists.txt reads it; `./run` builds it)

from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

# version, description, maintainer, license: read from package.xml
setup_args = generate_distutils_setup(
    packages=['dq_fk', 'dq_fk.algebra', 'dq_fk.kinematics',
              'dq_fk.kinematics.kernels', 'dq_fk.collision', 'dq_fk.description',
              'dq_fk.verification', 'dq_fk.ros',
              'dq_fk.render', 'dq_fk.system', 'dq_fk.cli'],
    package_dir={'': 'src'},
    # catkin relays these into <devel>/bin, which setup.bash puts on PATH
    scripts=['scripts/dq-fk'],
)

setup(**setup_args)
