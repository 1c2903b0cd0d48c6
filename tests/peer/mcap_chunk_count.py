"""Messages the Python `mcap` library reads from a possibly damaged file. Args: file.
- checked: chunk by chunk through the summary's chunk index, each chunk parsed and
  CRC-checked by mcap's StreamReader; a chunk it refuses counts 0 (what an indexed reader that
  checks CRCs and goes on past a bad chunk recovers).
- unchecked: mcap's indexed reader as it is by default (no CRC check), stopping at its first
  error.
Prints JSON."""
import io
import json
import sys

from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader

MAGIC = b"\x89MCAP0\r\n"
path = sys.argv[1]
data = open(path, "rb").read()
with open(path, "rb") as f:
    summary = make_reader(f).get_summary()
checked, refused = 0, 0
for ci in summary.chunk_indexes:
    raw = data[ci.chunk_start_offset:ci.chunk_start_offset + ci.chunk_length]
    n = 0
    try:
        for r in StreamReader(io.BytesIO(MAGIC + raw), skip_magic=False, validate_crcs=True).records:
            n += isinstance(r, Message)
    except Exception as e:  # a damaged chunk, or the end of the cut-out stream after it
        if n == 0:
            refused += 1
    checked += n
unchecked = 0
with open(path, "rb") as f:
    try:
        for _ in make_reader(f).iter_messages():
            unchecked += 1
    except Exception:
        pass
print(json.dumps({"checked": checked, "refused_chunks": refused, "unchecked": unchecked,
                  "chunks": len(summary.chunk_indexes)}))
