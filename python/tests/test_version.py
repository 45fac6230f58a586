"""platoon.__version__: CMake's project version, the one `platoon --version` prints."""

import re

import platoon
from conftest import SOURCE_DIR


def test_version_is_the_project_version(cli):
    cmake = (SOURCE_DIR / "CMakeLists.txt").read_text()
    expected = re.search(r"project\(platoon VERSION (\d+\.\d+\.\d+)", cmake).group(1)
    assert platoon.__version__ == expected
    assert cli("--version").stdout == expected + "\n"
