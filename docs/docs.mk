# docs/: figures drawn from a source in the repository. The SVG is committed, so a reader needs
# no tool; after changing the source, re-render and commit both.
#
#   make docs-figures   docs/architecture.svg from docs/architecture.dot with Graphviz's dot
#                       (`make deps` installs it). The SVG carries the sha256 of its source in
#                       a comment; tests/py/docs/test_architecture_figure.py checks that it is
#                       the rendering of the current source (it renders again, into
#                       DOCS_FIGURES_OUT=DIR, and compares) and that every path it names exists.

DOCS_FIGURES_OUT ?= docs
DOCS_FIGURES := $(DOCS_FIGURES_OUT)/architecture.svg

.PHONY: docs-figures
docs-figures: $(DOCS_FIGURES)

$(DOCS_FIGURES_OUT)/%.svg: docs/%.dot
	@mkdir -p $(@D)
	@echo "  DOT $@"
	@dot -Tsvg -Gcomment="source docs/$*.dot sha256 $$(sha256sum < $< | cut -d' ' -f1)" \
	    $< > $@.tmp && mv $@.tmp $@
