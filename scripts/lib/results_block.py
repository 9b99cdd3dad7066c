"""Replaces one generated block of docs/results.md, between
`<!-- BEGIN name ... -->` and `<!-- END name -->`, leaving everything else as it is. A missing
block is appended at the end. The file is replaced atomically."""
import os


def replace_block(doc, name, lines):
    begin_tag, end_tag = "<!-- BEGIN " + name, "<!-- END " + name + " -->"
    text = open(doc).read() if os.path.exists(doc) else "# Results\n\n"
    block = "\n".join(lines)
    begin = text.find(begin_tag)
    end = text.find(end_tag)
    if begin >= 0 and end > begin:
        text = text[:begin] + block + text[end + len(end_tag):]
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    tmp = doc + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, doc)


def read_block(doc, name):
    """The text between the markers (without them), or None."""
    text = open(doc).read()
    begin = text.find("<!-- BEGIN " + name)
    end = text.find("<!-- END " + name + " -->")
    if begin < 0 or end < begin:
        return None
    return text[text.find("\n", begin) + 1:end]
