"""What every thesis-report figure shares: the constraints' colours, the legend above the panels, the title."""

from pathlib import Path

COLORS = {"D": "tab:red", "P": "tab:blue", "S": "tab:green"}


def finish(fig, example, constraints, png):
    """Legend of ``constraints`` above the panels, the example's title, saved to ``png``; returns ``png``."""
    import matplotlib.pyplot as plt

    handles = [plt.Line2D([], [], color=COLORS[c], label=c) for c in constraints]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), frameon=False)
    fig.suptitle(f"{example.section} {example.name}: {example.title}", y=0.995, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return png
