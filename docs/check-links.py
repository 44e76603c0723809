#!/usr/bin/env python3
"""Usage: python3 docs/check-links.py [REPO_ROOT]
Checks every relative link of README.md, docs/**.md and data-samples/README.md: the file exists and,
for an #anchor into a Markdown file, a heading with that GitHub-style slug exists. Prints the broken
ones; exit code 1 if any."""
import re, sys, pathlib, unicodedata
root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else '.').resolve()
files = [root / 'README.md'] + sorted((root / 'docs').rglob('*.md')) + [root / 'data-samples' / 'README.md']
def slug(h):
    h = re.sub(r'`|\*', '', h.strip()).lower()
    out = ''.join(c for c in h if c in ' -_' or unicodedata.category(c)[0] in 'LN')
    return out.replace(' ', '-')
def anchors(p):
    seen, res = {}, set()
    in_code = False
    for line in p.read_text().split('\n'):
        if line.startswith('```'): in_code = not in_code
        m = None if in_code else re.match(r'^#{1,6} (.*)', line)
        if m:
            s = slug(m.group(1)); n = seen.get(s, 0); seen[s] = n + 1
            res.add(s if n == 0 else f'{s}-{n}')
    return res
bad = 0; count = 0
for f in files:
    text = f.read_text()
    text = re.sub(r'```.*?```', '', text, flags=re.S)
    for m in re.finditer(r'\]\(([^)\s]+)\)', text):
        link = m.group(1)
        if re.match(r'[a-z]+:', link): continue
        count += 1
        path, _, frag = link.partition('#')
        target = (f.parent / path).resolve() if path else f
        if not target.exists():
            print(f'{f.relative_to(root)}: missing {link}'); bad += 1; continue
        if frag and target.suffix == '.md' and frag not in anchors(target):
            print(f'{f.relative_to(root)}: no anchor #{frag} in {target.relative_to(root)}'); bad += 1
print(f'{count} relative links checked, {bad} broken')
sys.exit(1 if bad else 0)
