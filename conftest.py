"""Root of the test run: the package is imported before any of its modules is collected.

With ``--import-mode=importlib``, doctests of ``cmtool/bearing.py`` collected before the
package would be imported executes that file as a second ``cmtool.bearing``, whose classes
are not those the rest of the package checks against ("bearing must be a BearingGeometry,
got BearingGeometry").
"""

import cmtool  # noqa: F401
