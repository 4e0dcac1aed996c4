"""agentTool III (aT3) goal and role models: ``.goal``/``.role`` XML in, ``.gmods`` out,
and back (docs/compatibility.md). Reading never executes anything from the file: the XML
is read by expat with document types and entities refused."""

from gmodsctl.at3.reader import At3Failure, load_at3, read_at3, sibling_roles
from gmodsctl.at3.writer import export_model

__all__ = ["At3Failure", "export_model", "load_at3", "read_at3", "sibling_roles"]
